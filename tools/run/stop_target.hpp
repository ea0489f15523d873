// The session a signal watcher stops (tools/run/mapping_session.hpp uses it for MappingSession).
#pragma once

#include <mutex>

namespace evigrid::cli {

/// attach() points the target at a running session until the returned guard is released or
/// destroyed (declare the guard after the session, so it goes first). A mutex, not an atomic
/// pointer: a stop request already running on the watcher thread completes before the target can
/// be cleared, and so before the session is destroyed. `Session` needs request_stop().
template <class Session>
class BasicStopTarget {
 public:
  class Attachment {
   public:
    explicit Attachment(BasicStopTarget& t) : target_(&t) {}
    Attachment(const Attachment&) = delete;
    Attachment& operator=(const Attachment&) = delete;
    ~Attachment() { release(); }
    void release() {
      if (target_ != nullptr) target_->set(nullptr);
      target_ = nullptr;
    }

   private:
    BasicStopTarget* target_;
  };
  /// From the watcher thread: stops the attached session, if any.
  void request_stop() {
    std::lock_guard lock(mutex_);
    if (session_ != nullptr) session_->request_stop();
  }
  [[nodiscard]] Attachment attach(Session& s) {
    set(&s);
    return Attachment(*this);
  }

 private:
  void set(Session* s) {
    std::lock_guard lock(mutex_);
    session_ = s;
  }
  std::mutex mutex_;
  Session* session_ = nullptr;
};

}  // namespace evigrid::cli
