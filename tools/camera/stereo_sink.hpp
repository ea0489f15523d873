// The stereo stream of `evigrid record`: a Publisher<StereoPair> the GigE driver fills, whose
// publish() hands each pair to a writer (RobotcarWriter::write_stereo under the recorder's lock)
// on the driver thread. One slot, reused for every pair (its images keep their buffers), so nothing
// is allocated per pair after the first. RobotCar timestamps must increase strictly: a pair whose
// stamp does not is skipped and counted. A failed write (reported through `failed`) makes
// acquire() return nullptr, which stops the driver.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <utility>

#include "drivers/common/driver_log.hpp"
#include "evigrid/messages.hpp"
#include "evigrid/publisher.hpp"

namespace evigrid::cli {

class StereoSink final : public Publisher<StereoPair> {
 public:
  /// `write` stores one pair; `failed` says whether writing has failed (then recording stops).
  StereoSink(std::function<void(const StereoPair&)> write, std::function<bool()> failed)
      : write_(std::move(write)), failed_(std::move(failed)) {}

  StereoPair* acquire() override { return failed_() ? nullptr : &slot_; }
  void publish(StereoPair* pair) override {
    const std::int64_t t = to_micros(pair->stamp);
    if (last_us_ && t <= *last_us_) {
      drivers::count_fault(non_increasing_, "record", "stereo pair with a non-increasing stamp skipped");
      return;
    }
    write_(*pair);
    last_us_ = t;
    ++written_;
  }
  void discard(StereoPair* /*pair*/) override {}

  [[nodiscard]] std::uint64_t written() const { return written_; }
  [[nodiscard]] std::uint64_t skipped() const { return non_increasing_.count(); }

 private:
  std::function<void(const StereoPair&)> write_;
  std::function<bool()> failed_;
  StereoPair slot_;
  std::optional<std::int64_t> last_us_;
  std::uint64_t written_ = 0;
  drivers::RateLimitedCounter non_increasing_;
};

}  // namespace evigrid::cli
