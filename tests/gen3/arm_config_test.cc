// The lab config of the Kortex arms: the example files load, bad files name the file and field.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/error.h"
#include "gen3/kortex/arm_config.h"

namespace slb::kortex {
namespace {

namespace fs = std::filesystem;

fs::path Data() { return fs::path(SLB_TEST_DATA_DIR); }

std::string ErrorOf(const fs::path& file) {
  try {
    LoadLabArms(file);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

class TempFile {
 public:
  explicit TempFile(const std::string& text) {
    path_ = fs::temp_directory_path() /
            ("slb_kortex_cfg_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++) + ".toml");
    std::ofstream(path_) << text;
  }
  ~TempFile() { fs::remove(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

TEST(ArmConfig, ThePapersTwoArms) {
  const LabArms lab = LoadLabArms(Data() / "lab/gen3_arms.toml");
  ASSERT_EQ(lab.arms.size(), 2u);
  EXPECT_EQ(lab.arms[0].mount, "left");
  EXPECT_EQ(lab.arms[0].address, "192.168.1.10");
  EXPECT_EQ(lab.arms[1].address, "192.168.1.11");
  EXPECT_EQ(lab.arms[1].tcp_port, 10000);
  EXPECT_EQ(lab.arms[1].udp_port, 10001);
  EXPECT_EQ(lab.arms[1].tcp_length_order, ByteOrder::kBig) << "Kinova's clients' order";
  EXPECT_EQ(lab.arms[0].connection_inactivity_timeout_ms, 2000u);
  EXPECT_EQ(lab.credentials_file, Data() / "lab/gen3_credentials.toml");
  std::string warning;
  const Credentials c = LoadCredentials(lab.credentials_file, &warning);
  EXPECT_EQ(c.username, "admin");
  const LabArms virt = LoadLabArms(Data() / "lab/gen3_arms_virtual.toml");
  EXPECT_EQ(virt.arms[1].address, "127.0.0.3");

  const ArmConnection known = ConnectionFor(lab, "192.168.1.11", -1, 20001);
  EXPECT_EQ(known.mount, "right");
  EXPECT_EQ(known.udp_port, 20001);
  const ArmConnection other = ConnectionFor(lab, "10.0.0.7", 11000, -1);
  EXPECT_EQ(other.mount, "");
  EXPECT_EQ(other.tcp_port, 11000);
  EXPECT_EQ(other.udp_port, 10001);
  EXPECT_EQ(other.tcp_length_order, ByteOrder::kBig);
}

TEST(ArmConfig, TheByteOrderIsASettingBigByDefault) {
  TempFile unset("credentials = \"c.toml\"\n[[arm]]\nmount = \"l\"\naddress = \"1.2.3.4\"\n");
  EXPECT_EQ(LoadLabArms(unset.path()).arms[0].tcp_length_order, ByteOrder::kBig);
  EXPECT_EQ(ArmConnection{}.tcp_length_order, ByteOrder::kBig);
  TempFile little(
      "credentials = \"c.toml\"\n[kortex]\ntcp_length_byte_order = \"little\"\n[[arm]]\nmount = \"l\"\n"
      "address = \"1.2.3.4\"\n[[arm]]\nmount = \"r\"\naddress = \"1.2.3.5\"\ntcp_length_byte_order = \"big\"\n");
  const LabArms lab = LoadLabArms(little.path());
  EXPECT_EQ(lab.arms[0].tcp_length_order, ByteOrder::kLittle) << "kept when a lab sets it";
  EXPECT_EQ(lab.arms[1].tcp_length_order, ByteOrder::kBig) << "per arm";
}

TEST(ArmConfig, BadFilesNameTheField) {
  TempFile typo(
      "credentials = \"c.toml\"\n[kortex]\ntcp_prot = 10000\n[[arm]]\nmount = \"l\"\naddress = "
      "\"1.2.3.4\"\n");
  EXPECT_NE(ErrorOf(typo.path()).find(":3: kortex.tcp_prot: unknown field"), std::string::npos)
      << ErrorOf(typo.path());
  TempFile addr("credentials = \"c.toml\"\n[[arm]]\nmount = \"l\"\naddress = \"arm-left\"\n");
  EXPECT_NE(ErrorOf(addr.path()).find("arm[0].address: expected an IPv4 address"), std::string::npos)
      << ErrorOf(addr.path());
  TempFile port(
      "credentials = \"c.toml\"\n[[arm]]\nmount = \"l\"\naddress = \"1.2.3.4\"\nudp_port = 70000\n");
  EXPECT_NE(ErrorOf(port.path()).find("arm[0].udp_port: expected an integer in [1, 65535]"),
            std::string::npos)
      << ErrorOf(port.path());
  TempFile order(
      "credentials = \"c.toml\"\n[kortex]\ntcp_length_byte_order = \"network\"\n[[arm]]\nmount = \"l\"\n"
      "address = \"1.2.3.4\"\n");
  EXPECT_NE(ErrorOf(order.path()).find("expected \"little\" or \"big\""), std::string::npos)
      << ErrorOf(order.path());
  TempFile twice(
      "credentials = \"c.toml\"\n[[arm]]\nmount = \"l\"\naddress = \"1.2.3.4\"\n[[arm]]\nmount = \"l\"\n"
      "address = \"1.2.3.5\"\n");
  EXPECT_NE(ErrorOf(twice.path()).find("given twice"), std::string::npos) << ErrorOf(twice.path());
  TempFile none("credentials = \"c.toml\"\n");
  EXPECT_NE(ErrorOf(none.path()).find("arm"), std::string::npos) << ErrorOf(none.path());

  TempFile cred("username = \"admin\"\n");
  std::string warning;
  try {
    LoadCredentials(cred.path(), &warning);
    FAIL() << "a credentials file without a password loaded";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("password: missing field"), std::string::npos) << e.what();
  }
  TempFile open_cred("username = \"a\"\npassword = \"b\"\n");
  fs::permissions(open_cred.path(), fs::perms::owner_read | fs::perms::others_read);
  LoadCredentials(open_cred.path(), &warning);
  EXPECT_NE(warning.find("chmod 600"), std::string::npos);
}

}  // namespace
}  // namespace slb::kortex
