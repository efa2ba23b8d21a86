// A one-node Slurm cluster on this machine, for the test that starts it: munged with a generated
// key, slurmctld and slurmd with a generated slurm.conf, every file (state, spool, logs, sockets,
// PID files) in the directory it is given, on loopback, on ports that were free a moment before.
// Debian 12's slurm-wlm 22.05 and munge (scripts/setup); root, as slurmd must be.
//
// It stops what it started by the PIDs it started, whatever happens: the destructor cancels the
// cluster's jobs and waits for them to leave the queue, then sends SIGTERM to slurmd, slurmctld
// and munged (SIGKILL after 10 s) and reaps them; the test process is the subreaper of what they
// leave (slurmd's slurmstepd detach from it), so a step still alive then is a child of the test's
// and is stopped by its PID too. Each daemon also gets PR_SET_PDEATHSIG, so that it dies with a
// test process that is killed.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/subprocess.h"
#include "tests/support/test_files.h"

namespace slb::testing {

class SlurmCluster {
 public:
  /// `dir`: where everything goes (created); nothing starts before Start().
  explicit SlurmCluster(std::filesystem::path dir) : dir_(std::move(dir)) {
    std::filesystem::create_directories(dir_ / "state");
    std::filesystem::create_directories(dir_ / "spool");
  }
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;
  ~SlurmCluster() { Stop(); }

  /// Starts munged, slurmctld and slurmd and waits (30 s at most) until the node is idle. "" when it
  /// is; else why not, with the daemons' logs. Sets SLURM_CONF in this process's environment, so
  /// that the Slurm commands it runs (and the jobs, which inherit it) talk to this cluster.
  std::string Start() {
    ::prctl(PR_SET_CHILD_SUBREAPER, 1);
    for (const char* tool : {"munged", "slurmctld", "slurmd", "sbatch", "squeue", "scancel", "sinfo"}) {
      if (RunCommand(std::string("command -v ") + tool).exit_code != 0) {
        return std::string(tool) + " not found: scripts/setup installs slurm-wlm and munge";
      }
    }
    if (::geteuid() != 0) return "slurmd must run as root (CI does): uid " + std::to_string(::geteuid());
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    host_ = std::string(host).substr(0, std::string(host).find('.'));
    {  // The key: 1024 random bytes, owner-only, as munged demands.
      std::ifstream random("/dev/urandom", std::ios::binary);
      std::string bytes(1024, '\0');
      random.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      testutil::WriteBytes(dir_ / "munge.key", bytes);
      ::chmod((dir_ / "munge.key").c_str(), 0600);
    }
    const int ctld_port = FreePort(), slurmd_port = FreePort();
    if (ctld_port <= 0 || slurmd_port <= 0 || ctld_port == slurmd_port) return "no free loopback port";
    const std::string d = dir_.string();
    conf_ = d + "/slurm.conf";
    testutil::WriteBytes(conf_,
                         "# A one-node cluster for one test (tests/studies/slurm_cluster.h).\n"
                         "ClusterName=slbtest\n"
                         "SlurmctldHost=" +
                             host_ +
                             "(127.0.0.1)\n"
                             "SlurmctldPort=" +
                             std::to_string(ctld_port) +
                             "\n"
                             "SlurmdPort=" +
                             std::to_string(slurmd_port) +
                             "\n"
                             "SlurmUser=root\nSlurmdUser=root\n"
                             "AuthType=auth/munge\nCredType=cred/munge\n"
                             "AuthInfo=socket=" +
                             d +
                             "/munge.socket\n"
                             "StateSaveLocation=" +
                             d +
                             "/state\n"
                             "SlurmdSpoolDir=" +
                             d +
                             "/spool\n"
                             "SlurmctldPidFile=" +
                             d +
                             "/slurmctld.pid\n"
                             "SlurmdPidFile=" +
                             d +
                             "/slurmd.pid\n"
                             "SlurmctldLogFile=" +
                             d +
                             "/slurmctld.log\n"
                             "SlurmdLogFile=" +
                             d +
                             "/slurmd.log\n"
                             "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                             "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
                             "MpiDefault=none\nSwitchType=switch/none\nReturnToService=2\n"
                             "SlurmdParameters=config_overrides\n"
                             "AccountingStorageType=accounting_storage/none\n"
                             "JobAcctGatherType=jobacct_gather/none\nJobCompType=jobcomp/none\n"
                             "NodeName=" +
                             host_ + " NodeAddr=127.0.0.1 CPUs=" +
                             std::to_string(std::max(1u, std::thread::hardware_concurrency())) +
                             " State=UNKNOWN\n"
                             "PartitionName=test Nodes=" +
                             host_ + " Default=YES MaxTime=INFINITE State=UP\n");
    ::setenv("SLURM_CONF", conf_.c_str(), 1);
    munged_ =
        Launch({"/usr/sbin/munged", "-F", "-f", "--key-file=" + d + "/munge.key",
                "--socket=" + d + "/munge.socket", "--pid-file=" + d + "/munged.pid",
                "--log-file=" + d + "/munged.log", "--seed-file=" + d + "/munged.seed", "--num-threads=2"},
               d + "/munged.out");
    if (!WaitFor([&] { return std::filesystem::exists(d + "/munge.socket"); }, 10))
      return "munged did not start\n" + Logs();
    slurmctld_ = Launch({"/usr/sbin/slurmctld", "-D", "-f", conf_}, d + "/slurmctld.out");
    slurmd_ = Launch({"/usr/sbin/slurmd", "-D", "-f", conf_, "-N", host_}, d + "/slurmd.out");
    const bool idle = WaitFor(
        [&] {
          const CommandResult r = RunCommand("sinfo -h -o %T");
          return r.exit_code == 0 && r.out.find("idle") != std::string::npos;
        },
        30);
    if (!idle)
      return "the node did not come up idle (sinfo: " + RunCommand("sinfo -h -o %T").out + ")\n" + Logs();
    return "";
  }

  /// The daemons' output and logs, for a failure's message.
  std::string Logs() const {
    std::string s;
    for (const char* f :
         {"munged.out", "munged.log", "slurmctld.out", "slurmctld.log", "slurmd.out", "slurmd.log"}) {
      const std::string text = testutil::ReadBytes(dir_ / f);
      if (!text.empty())
        s += "---- " + std::string(f) + "\n" + text.substr(text.size() > 6000 ? text.size() - 6000 : 0);
    }
    return s;
  }

  /// Cancels the cluster's jobs, waits for the queue to empty (30 s), stops the daemons by their PIDs
  /// and then any process they left behind as this process's child. Idempotent.
  void Stop() {
    if (slurmctld_ > 0) {
      RunCommand("scancel --me");
      WaitFor(
          [] {
            const CommandResult r = RunCommand("squeue -h --me -o %i");
            return r.exit_code != 0 || r.out.find_first_not_of(" \n") == std::string::npos;
          },
          30);
    }
    for (pid_t* pid : {&slurmd_, &slurmctld_, &munged_}) {
      StopPid(*pid);
      *pid = -1;
    }
    for (const pid_t orphan : Children()) StopPid(orphan);  // slurmstepd, and what a job started
    while (::waitpid(-1, nullptr, WNOHANG) > 0) {
    }
  }

  const std::string& conf() const { return conf_; }
  const std::filesystem::path& dir() const { return dir_; }

  /// Waits until `done()` (polled every 100 ms) for at most `seconds`.
  template <typename F>
  static bool WaitFor(F&& done, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return true;
  }

 private:
  static int FreePort() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return -1;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    int port = -1;
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0) {
      port = ntohs(a.sin_port);
    }
    ::close(fd);
    return port;
  }

  // Starts argv with stdout and stderr in `log`; the child dies with this process (PDEATHSIG).
  static pid_t Launch(const std::vector<std::string>& argv, const std::string& log) {
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    return pid;
  }

  // SIGTERM, up to 10 s, then SIGKILL; reaped (it is this process's child).
  static void StopPid(pid_t pid) {
    if (pid <= 0) return;
    ::kill(pid, SIGTERM);
    const bool gone = WaitFor([pid] { return ::waitpid(pid, nullptr, WNOHANG) == pid; }, 10);
    if (!gone) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }

  // The PIDs whose parent is this process (from /proc/PID/stat's fourth field).
  static std::vector<pid_t> Children() {
    std::vector<pid_t> out;
    const pid_t me = ::getpid();
    for (const auto& e : std::filesystem::directory_iterator("/proc")) {
      const std::string name = e.path().filename().string();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      const std::string stat = testutil::ReadBytes(e.path() / "stat");
      const std::size_t close = stat.rfind(')');
      if (close == std::string::npos) continue;
      char state = 0;
      int ppid = 0;
      if (std::sscanf(stat.c_str() + close + 1, " %c %d", &state, &ppid) == 2 && ppid == me) {
        out.push_back(static_cast<pid_t>(std::stoi(name)));
      }
    }
    return out;
  }

  std::filesystem::path dir_;
  std::string host_, conf_;
  pid_t munged_{-1}, slurmctld_{-1}, slurmd_{-1};
};

}  // namespace slb::testing
