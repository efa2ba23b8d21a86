#include "store/recorder.h"

#include <chrono>
#include <cstdio>
#include <exception>

#include "common/error.h"
#include "store/database.h"
#include "store/schema.h"

namespace slb::store {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

Recorder::Recorder(Database* database, const RecorderOptions& options)
    : options_(options), path_(database->path()), queue_(options.queue_capacity) {
  SLB_DEMAND(options.batch_rows > 0 && options.batch_period_ms > 0, "bad RecorderOptions");
  if (database->read_only()) throw Error(path_ + ": cannot record into a database opened read-only");
  if (path_ == ":memory:") throw Error("the Recorder needs a database file, not :memory:");
  OpenOptions open;
  open.busy_timeout_ms = options.busy_timeout_ms;
  open.operation_busy_timeout_ms = options.busy_timeout_ms;
  open.secondary = true;
  connection_ = OpenDatabase(path_, open);
  inserter_ = std::make_unique<SampleInserter>(connection_.get());
  batch_.reserve(options.batch_rows);
  writer_ = std::thread([this] { Run(); });
}

Recorder::~Recorder() {
  try {
    Close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slb store: recorder: %s\n", e.what());
  }
}

void Recorder::Run() {
  const auto period = std::chrono::milliseconds(options_.batch_period_ms);
  Clock::time_point oldest{};
  AnySample item;
  for (;;) {
    bool got = false;
    while (batch_.size() < options_.batch_rows && queue_.TryPop(&item)) {
      if (batch_.empty()) oldest = Clock::now();
      batch_.push_back(item);
      got = true;
    }
    const bool stopping = stop_.load(std::memory_order_acquire);
    const bool flushing = flush_waiters_.load(std::memory_order_acquire) > 0;
    if (!batch_.empty() && (batch_.size() >= options_.batch_rows || flushing || stopping ||
                            Clock::now() - oldest >= period)) {
      WriteBatch();
    }
    if (stopping && batch_.empty() && queue_.popped() == queue_.pushed()) break;
    if (!got) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void Recorder::WriteBatch() {
  std::array<int64_t, kNumStreams> written{};
  std::array<int64_t, kNumStreams> rejected{};
  const auto start = Clock::now();
  std::string error;
  try {
    Transaction tx(connection_.get());
    for (const AnySample& sample : batch_) {
      const auto k = sample.index();
      const bool ok = std::visit([this](const auto& s) { return inserter_->Insert(s); }, sample);
      (ok ? written : rejected)[k] += 1;
    }
    tx.Commit();
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Stats& st = writer_stats_;
    if (error.empty()) {
      for (std::size_t k = 0; k < kNumStreams; ++k) {
        st.written[k] += written[k];
        st.rejected[k] += rejected[k];
      }
      ++st.commits;
    } else {
      st.failed += static_cast<int64_t>(batch_.size());
      st.last_error = error;
    }
    if (batch_.size() > st.largest_batch) st.largest_batch = batch_.size();
    if (ms > st.longest_commit_ms) st.longest_commit_ms = ms;
    committed_ += batch_.size();
  }
  batch_.clear();
  committed_cv_.notify_all();
}

void Recorder::ThrowIfFailed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (writer_stats_.failed > 0) {
    throw Error(path_ + ": recorder: " + std::to_string(writer_stats_.failed) +
                " samples could not be stored; last error: " + writer_stats_.last_error);
  }
}

void Recorder::Flush() {
  // Positions are handled in the order they were claimed (one consumer), so once `committed_`
  // reaches the number of positions claimed now, every earlier push is stored.
  const std::size_t target = queue_.pushed();
  if (writer_.joinable()) {
    flush_waiters_.fetch_add(1, std::memory_order_acq_rel);
    {
      std::unique_lock<std::mutex> lock(mutex_);
      committed_cv_.wait(lock, [&] { return committed_ >= target; });
    }
    flush_waiters_.fetch_sub(1, std::memory_order_acq_rel);
  }
  ThrowIfFailed();
}

void Recorder::Close() {
  if (writer_.joinable()) {
    closed_.store(true, std::memory_order_seq_cst);
    stop_.store(true, std::memory_order_release);
    writer_.join();
    // A Push that passed the closed_ check just before Close may have landed after the writer's
    // last look: store it here, on this thread (the writer is gone, so the connection is ours).
    AnySample item;
    while (queue_.TryPop(&item)) {
      batch_.push_back(item);
      if (batch_.size() >= options_.batch_rows) WriteBatch();
    }
    if (!batch_.empty()) WriteBatch();
  }
  ThrowIfFailed();
}

Recorder::Stats Recorder::GetStats() const {
  Stats st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    st = writer_stats_;
  }
  for (std::size_t k = 0; k < kNumStreams; ++k) {
    st.accepted[k] = accepted_[k].load(std::memory_order_relaxed);
    st.dropped[k] = dropped_[k].load(std::memory_order_relaxed);
  }
  return st;
}

}  // namespace slb::store
