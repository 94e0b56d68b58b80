// The in-process transport (see transport.hpp).
#include "components/transport.hpp"

#include <chrono>

namespace detour {
namespace {
int64_t wall_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

bool MemoryTransport::publish(const std::string& channel, const void* data, int size) {
  if (size < 0 || (data == nullptr && size > 0)) return false;
  const auto* p = static_cast<const uint8_t*>(data);
  Queued m{channel, std::vector<uint8_t>(p, p + size), wall_now_us()};
  if (delivery_ == Delivery::kSynchronous) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      ++published_;
    }
    deliver(m);
    return true;
  }
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.push_back(std::move(m));
    ++published_;
  }
  cv_.notify_all();
  return true;
}

int MemoryTransport::subscribe(const std::string& channel_regex, Handler handler) {
  subs_.push_back(Subscription{channel_regex, std::regex(channel_regex), std::move(handler)});
  return static_cast<int>(subs_.size()) - 1;
}

void MemoryTransport::unsubscribe(int id) {
  if (id >= 0 && id < static_cast<int>(subs_.size())) subs_[static_cast<std::size_t>(id)].handler = nullptr;
}

void MemoryTransport::deliver(const Queued& m) {
  const RawMessage raw{m.data.data(), static_cast<uint32_t>(m.data.size()), m.recv_utime};
  // By index: a handler may subscribe more (the new subscription hears the next message).
  for (std::size_t i = 0; i < subs_.size(); ++i) {
    const Subscription& s = subs_[i];
    if (s.handler && (s.regex_text == m.channel || std::regex_match(m.channel, s.regex))) {
      Handler h = s.handler;  // the vector may grow during the call
      h(raw, m.channel);
    }
  }
}

int MemoryTransport::handle(int timeout_ms) {
  std::deque<Queued> batch;
  {
    std::unique_lock<std::mutex> lock(mu_);
    if (queue_.empty() && timeout_ms > 0)
      cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [this] { return !queue_.empty(); });
    batch.swap(queue_);
  }
  for (const Queued& m : batch) deliver(m);
  return static_cast<int>(batch.size());
}

std::size_t MemoryTransport::pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.size();
}

int64_t MemoryTransport::published() const {
  std::lock_guard<std::mutex> lock(mu_);
  return published_;
}

}  // namespace detour
