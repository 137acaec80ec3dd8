// The libgpiod 1.6 GPIO backend (uAPI v1 under it): the marker line is requested as an output, the
// photodiode line for both-edge events; events are read in batches of the kernel FIFO's size until
// the FIFO is empty.

#include <gpiod.h>
#include <time.h>

#include <array>
#include <cerrno>
#include <cstring>

#include "signcom/platform/clock.h"
#include "signcom/platform/gpio.h"

namespace signcom::platform {
namespace {

constexpr std::int64_t kDayNs = 86'400'000'000'000;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

std::string errno_text() {
  return std::strerror(errno);
}

class GpiodGpio final : public Gpio {
 public:
  GpiodGpio(gpiod_chip* chip, std::string chip_name) : chip_(chip), chip_name_(std::move(chip_name)) {}
  ~GpiodGpio() override {
    if (marker_ != nullptr) gpiod_line_release(marker_);
    if (photodiode_ != nullptr) gpiod_line_release(photodiode_);
    gpiod_chip_close(chip_);
  }

  Result<void> request(const GpioConfig& config) {
    if (config.marker_line >= 0) {
      auto line = get_line(config.marker_line);
      if (!line) return std::unexpected(line.error());
      if (gpiod_line_request_output(*line, config.consumer.c_str(), 0) != 0) {
        return fail(ErrorCode::io, where(config.marker_line),
                    "requesting the marker line as an output failed: " + errno_text());
      }
      marker_ = *line;
    }
    if (config.photodiode_line >= 0) {
      auto line = get_line(config.photodiode_line);
      if (!line) return std::unexpected(line.error());
      gpiod_line_request_config request{};
      request.consumer = config.consumer.c_str();
      request.request_type = GPIOD_LINE_REQUEST_EVENT_BOTH_EDGES;
      request.flags = config.photodiode_active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
      if (gpiod_line_request(*line, &request, 0) != 0) {
        return fail(ErrorCode::io, where(config.photodiode_line),
                    "requesting both-edge events on the photodiode line failed: " + errno_text());
      }
      photodiode_ = *line;
    }
    return {};
  }

  Result<void> set_marker(bool high) override {
    if (marker_ == nullptr) return fail(ErrorCode::unsupported, chip_name_, "no marker line configured");
    if (gpiod_line_set_value(marker_, high ? 1 : 0) != 0) {
      return fail(ErrorCode::io, chip_name_, "setting the marker line failed: " + errno_text());
    }
    if (high) ++stats_.marker_pulses;
    return {};
  }

  Result<bool> photodiode_value() override {
    if (photodiode_ == nullptr) {
      return fail(ErrorCode::unsupported, chip_name_, "no photodiode line configured");
    }
    const int value = gpiod_line_get_value(photodiode_);
    if (value < 0)
      return fail(ErrorCode::io, chip_name_, "reading the photodiode line failed: " + errno_text());
    return value == 1;
  }

  int event_fd() const override { return photodiode_ == nullptr ? -1 : gpiod_line_event_get_fd(photodiode_); }

  Result<std::size_t> read_events(std::span<GpioEdgeEvent> out, int timeout_ms) override {
    if (photodiode_ == nullptr) {
      return fail(ErrorCode::unsupported, chip_name_, "no photodiode line configured");
    }
    std::size_t count = 0;
    bool first = true;
    while (count < out.size()) {
      const int wait_ms = first ? timeout_ms : 0;
      first = false;
      timespec timeout{wait_ms / 1000, static_cast<long>(wait_ms % 1000) * 1'000'000};
      const int ready = gpiod_line_event_wait(photodiode_, wait_ms < 0 ? nullptr : &timeout);
      if (ready < 0)
        return fail(ErrorCode::io, chip_name_, "waiting for line events failed: " + errno_text());
      if (ready == 0) break;
      std::array<gpiod_line_event, kGpioKernelEventFifo> batch{};
      const std::size_t want = std::min(batch.size(), out.size() - count);
      const int got = gpiod_line_event_read_multiple(photodiode_, batch.data(), static_cast<unsigned>(want));
      if (got < 0) return fail(ErrorCode::io, chip_name_, "reading line events failed: " + errno_text());
      if (static_cast<std::size_t>(got) == kGpioKernelEventFifo) ++stats_.full_reads;
      for (int i = 0; i < got; ++i) out[count++] = convert(batch[static_cast<std::size_t>(i)]);
    }
    return count;
  }

  GpioStats stats() const override { return stats_; }

 private:
  std::string where(int offset) const { return chip_name_ + " line " + std::to_string(offset); }

  Result<gpiod_line*> get_line(int offset) {
    gpiod_line* line = gpiod_chip_get_line(chip_, static_cast<unsigned>(offset));
    if (line == nullptr) {
      return fail(ErrorCode::not_found, where(offset),
                  "no such line (the chip has " + std::to_string(gpiod_chip_num_lines(chip_)) + " lines)");
    }
    return line;
  }

  GpioEdgeEvent convert(const gpiod_line_event& event) {
    std::int64_t stamp = std::int64_t{event.ts.tv_sec} * 1'000'000'000 + event.ts.tv_nsec;
    if (!clock_known_) {
      realtime_clock_ = stamp > monotonic_ns() + kDayNs;
      clock_known_ = true;
    }
    if (realtime_clock_) {
      stamp -= realtime_ns() - monotonic_ns();
      ++stats_.realtime_stamps;
    }
    const GpioEdge edge =
        event.event_type == GPIOD_LINE_EVENT_RISING_EDGE ? GpioEdge::rising : GpioEdge::falling;
    if (have_last_ && edge == last_edge_) ++stats_.repeated_edges;
    have_last_ = true;
    last_edge_ = edge;
    ++stats_.events;
    return {stamp, edge};
  }

  gpiod_chip* chip_;
  std::string chip_name_;
  gpiod_line* marker_ = nullptr;
  gpiod_line* photodiode_ = nullptr;
  GpioStats stats_;
  bool clock_known_ = false;
  bool realtime_clock_ = false;
  bool have_last_ = false;
  GpioEdge last_edge_ = GpioEdge::rising;
};

}  // namespace

Result<std::unique_ptr<Gpio>> open_gpio(const GpioConfig& config) {
  gpiod_chip* chip = gpiod_chip_open_lookup(config.chip.c_str());
  if (chip == nullptr) {
    return fail(ErrorCode::io, config.chip, "cannot open the GPIO chip: " + errno_text());
  }
  auto gpio = std::make_unique<GpiodGpio>(chip, config.chip);
  if (auto requested = gpio->request(config); !requested) return std::unexpected(requested.error());
  return std::unique_ptr<Gpio>(std::move(gpio));
}

std::string_view gpio_backend_name() {
  return "gpiod";
}

}  // namespace signcom::platform
