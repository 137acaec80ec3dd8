// A fake gpiochip for tests, loaded with LD_PRELOAD. open("/dev/gpiochip0") returns an eventfd whose
// ioctl()s model the GPIO character device uAPI v1 as the kernel's gpiolib-cdev.c serves it:
// GPIO_GET_CHIPINFO_IOCTL, GPIO_GET_LINEINFO_IOCTL, GPIO_GET_LINEHANDLE_IOCTL (a handle fd taking
// GPIOHANDLE_GET/SET_LINE_VALUES_IOCTL; SET on an input handle is EPERM) and GPIO_GET_LINEEVENT_IOCTL
// (an event fd taking GPIOHANDLE_GET_LINE_VALUES_IOCTL, read() of whole struct gpioevent_data records
// and poll()). Each event request has a FIFO of 16 events; an event arriving while it is full is
// dropped, as kfifo_in() does in the kernel. Active-low flags invert values and therefore edge ids,
// as in the kernel (the id follows the logical level after the edge). lstat/stat/access and the
// sysfs "dev" attribute are faked so that libgpiod 1.6's is_gpiochip_cdev() accepts the path.
//
// An output line is wired to an input line (GPIO17 -> GPIO27 by default): setting the output
// changes the input's level and queues edges. It checks OUR USE of the uAPI, not a kernel.
//
// Another process may drive input lines (a test-side "photodiode", fake_gpiochip.h): when
// FAKE_GPIOCHIP_CONTROL names a FIFO, the first open of the chip starts a thread that reads lines
// "LINE LEVEL TIMESTAMP_NS\n" from it and applies each as fake_gpiochip_drive does, until EOF.

#include <dlfcn.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <time.h>
#include <unistd.h>

#include <linux/gpio.h>

#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "fake_gpiochip.h"

namespace {

constexpr const char* kSysfsDev = "/sys/bus/gpio/devices/gpiochip0/dev";
constexpr unsigned kMajor = 254, kMinor = 0;
constexpr std::size_t kFifo = 16;

enum class FdKind : std::uint8_t { chip, handle, event };

struct Request {
  FdKind kind = FdKind::chip;
  std::uint32_t flags = 0;       // GPIOHANDLE_REQUEST_*
  std::uint32_t eventflags = 0;  // GPIOEVENT_REQUEST_* (event requests)
  std::array<unsigned, GPIOHANDLES_MAX> lines{};
  unsigned count = 0;
  std::deque<gpioevent_data> fifo;  // event requests only, at most kFifo entries
};

struct Line {
  int level = 0;  // physical level
  bool requested = false;
  bool output = false;
  bool active_low = false;
  int owner = -1;  // fd of the request holding it
  char consumer[GPIO_MAX_NAME_SIZE] = {};
};

std::recursive_mutex g_mutex;
std::array<Line, kFakeGpiochipLines> g_lines;
std::map<int, Request> g_fds;
FakeGpiochipStats g_stats;
FakeGpiochipConfig g_config;

using OpenFn = int (*)(const char*, int, ...);
using CloseFn = int (*)(int);
using ReadFn = ssize_t (*)(int, void*, size_t);
using IoctlFn = int (*)(int, unsigned long, ...);
using StatFn = int (*)(const char*, struct stat*);
using AccessFn = int (*)(const char*, int);

template <class Fn>
Fn next_fn(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

std::uint64_t now_ns() {
  timespec ts{};
  clock_gettime(g_config.realtime_stamps ? CLOCK_REALTIME : CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000u + static_cast<std::uint64_t>(ts.tv_nsec);
}

int fail_errno(int e) {
  ++g_stats.errors;
  errno = e;
  return -1;
}

void signal_ready(int fd, bool ready) {
  std::uint64_t value = 0;
  // The eventfd is non-blocking: reading clears it, writing sets it.
  [[maybe_unused]] const ssize_t r = next_fn<ReadFn>("read")(fd, &value, sizeof value);
  if (ready) {
    value = 1;
    [[maybe_unused]] const ssize_t w = write(fd, &value, sizeof value);
  }
}

int new_fd() {
  return eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
}

int logical(const Line& line) {
  return line.active_low ? !line.level : line.level;
}

// Sets a line's physical level; queues an edge event to the request watching it.
void set_level(unsigned offset, int level, std::uint64_t stamp) {
  Line& line = g_lines[offset];
  if (line.level == level) return;
  line.level = level;
  if (line.owner >= 0) {
    auto it = g_fds.find(line.owner);
    if (it != g_fds.end() && it->second.kind == FdKind::event) {
      Request& req = it->second;
      const bool rising_logical = logical(line) == 1;
      const std::uint32_t wanted =
          rising_logical ? GPIOEVENT_REQUEST_RISING_EDGE : GPIOEVENT_REQUEST_FALLING_EDGE;
      if ((req.eventflags & wanted) != 0) {
        if (req.fifo.size() >= kFifo) {
          ++g_stats.events_dropped;
        } else {
          gpioevent_data ev{};
          ev.timestamp = stamp == 0 ? now_ns() : stamp;
          ev.id = rising_logical ? GPIOEVENT_EVENT_RISING_EDGE : GPIOEVENT_EVENT_FALLING_EDGE;
          req.fifo.push_back(ev);
          ++g_stats.events_queued;
          signal_ready(it->first, true);
        }
      }
    }
  }
  if (g_config.wire_out >= 0 && offset == static_cast<unsigned>(g_config.wire_out) && g_config.wire_in >= 0 &&
      static_cast<unsigned>(g_config.wire_in) < kFakeGpiochipLines) {
    set_level(static_cast<unsigned>(g_config.wire_in), level, stamp);
  }
}

// Copies at most GPIO_MAX_NAME_SIZE - 1 bytes and zero-fills the rest, as strncpy would; spelt out
// because g++ 12 under -fsanitize=address flags the strncpy form (-Wstringop-truncation).
void copy_label(char* dst, const char* src) {
  std::size_t n = std::strlen(src);
  if (n > GPIO_MAX_NAME_SIZE - 1) n = GPIO_MAX_NAME_SIZE - 1;
  std::memset(dst, 0, GPIO_MAX_NAME_SIZE);
  std::memcpy(dst, src, n);
}

bool valid_handle_flags(std::uint32_t flags) {
  const std::uint32_t known = GPIOHANDLE_REQUEST_INPUT | GPIOHANDLE_REQUEST_OUTPUT |
                              GPIOHANDLE_REQUEST_ACTIVE_LOW | GPIOHANDLE_REQUEST_OPEN_DRAIN |
                              GPIOHANDLE_REQUEST_OPEN_SOURCE | GPIOHANDLE_REQUEST_BIAS_PULL_UP |
                              GPIOHANDLE_REQUEST_BIAS_PULL_DOWN | GPIOHANDLE_REQUEST_BIAS_DISABLE;
  if ((flags & ~known) != 0) return false;
  const bool in = (flags & GPIOHANDLE_REQUEST_INPUT) != 0, out = (flags & GPIOHANDLE_REQUEST_OUTPUT) != 0;
  if (in && out) return false;
  // Open drain/source only make sense for outputs (gpiolib-cdev's linehandle_validate_flags).
  if (!out && (flags & (GPIOHANDLE_REQUEST_OPEN_DRAIN | GPIOHANDLE_REQUEST_OPEN_SOURCE)) != 0) return false;
  return true;
}

int chip_ioctl(unsigned long request, void* arg) {
  switch (request) {
    case GPIO_GET_CHIPINFO_IOCTL: {
      auto* info = static_cast<gpiochip_info*>(arg);
      std::memset(info, 0, sizeof *info);
      copy_label(info->name, "gpiochip0");
      copy_label(info->label, kFakeGpiochipLabel);
      info->lines = kFakeGpiochipLines;
      return 0;
    }
    case GPIO_GET_LINEINFO_IOCTL: {
      auto* info = static_cast<gpioline_info*>(arg);
      if (info->line_offset >= kFakeGpiochipLines) return fail_errno(EINVAL);
      const Line& line = g_lines[info->line_offset];
      const std::uint32_t offset = info->line_offset;
      std::memset(info, 0, sizeof *info);
      info->line_offset = offset;
      std::snprintf(info->name, sizeof info->name, "GPIO%u", offset);
      if (line.requested) {
        info->flags |= GPIOLINE_FLAG_KERNEL;
        copy_label(info->consumer, line.consumer);
      }
      if (line.output) info->flags |= GPIOLINE_FLAG_IS_OUT;
      if (line.active_low) info->flags |= GPIOLINE_FLAG_ACTIVE_LOW;
      return 0;
    }
    case GPIO_GET_LINEHANDLE_IOCTL: {
      auto* req = static_cast<gpiohandle_request*>(arg);
      if (req->lines == 0 || req->lines > GPIOHANDLES_MAX || !valid_handle_flags(req->flags)) {
        return fail_errno(EINVAL);
      }
      for (unsigned i = 0; i < req->lines; ++i) {
        if (req->lineoffsets[i] >= kFakeGpiochipLines) return fail_errno(EINVAL);
        if (g_lines[req->lineoffsets[i]].requested) return fail_errno(EBUSY);
      }
      const int fd = new_fd();
      Request& r = g_fds[fd];
      r.kind = FdKind::handle;
      r.flags = req->flags;
      r.count = req->lines;
      for (unsigned i = 0; i < req->lines; ++i) {
        Line& line = g_lines[req->lineoffsets[i]];
        r.lines[i] = req->lineoffsets[i];
        line.requested = true;
        line.owner = fd;
        line.output = (req->flags & GPIOHANDLE_REQUEST_OUTPUT) != 0;
        line.active_low = (req->flags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
        copy_label(line.consumer, req->consumer_label);
        if (line.output) {
          const int value = req->default_values[i] != 0 ? 1 : 0;
          set_level(req->lineoffsets[i], line.active_low ? !value : value, 0);
        }
      }
      req->fd = fd;
      ++g_stats.handle_requests;
      return 0;
    }
    case GPIO_GET_LINEEVENT_IOCTL: {
      auto* req = static_cast<gpioevent_request*>(arg);
      if (req->lineoffset >= kFakeGpiochipLines) return fail_errno(EINVAL);
      // Events are for inputs only (gpiolib-cdev refuses OUTPUT and open drain/source here).
      if (!valid_handle_flags(req->handleflags) ||
          (req->handleflags & (GPIOHANDLE_REQUEST_OUTPUT | GPIOHANDLE_REQUEST_OPEN_DRAIN |
                               GPIOHANDLE_REQUEST_OPEN_SOURCE)) != 0 ||
          (req->eventflags & ~GPIOEVENT_REQUEST_BOTH_EDGES) != 0) {
        return fail_errno(EINVAL);
      }
      Line& line = g_lines[req->lineoffset];
      if (line.requested) return fail_errno(EBUSY);
      const int fd = new_fd();
      Request& r = g_fds[fd];
      r.kind = FdKind::event;
      r.flags = req->handleflags;
      r.eventflags = req->eventflags;
      r.count = 1;
      r.lines[0] = req->lineoffset;
      line.requested = true;
      line.owner = fd;
      line.output = false;
      line.active_low = (req->handleflags & GPIOHANDLE_REQUEST_ACTIVE_LOW) != 0;
      copy_label(line.consumer, req->consumer_label);
      req->fd = fd;
      ++g_stats.event_requests;
      return 0;
    }
    default:
      ++g_stats.unknown_ioctls;
      return fail_errno(ENOTTY);
  }
}

int request_ioctl(Request& r, unsigned long request, void* arg) {
  switch (request) {
    case GPIOHANDLE_GET_LINE_VALUES_IOCTL: {
      auto* data = static_cast<gpiohandle_data*>(arg);
      std::memset(data, 0, sizeof *data);
      for (unsigned i = 0; i < r.count; ++i) {
        data->values[i] = static_cast<std::uint8_t>(logical(g_lines[r.lines[i]]));
      }
      return 0;
    }
    case GPIOHANDLE_SET_LINE_VALUES_IOCTL: {
      if (r.kind != FdKind::handle || (r.flags & GPIOHANDLE_REQUEST_OUTPUT) == 0) return fail_errno(EPERM);
      const auto* data = static_cast<const gpiohandle_data*>(arg);
      for (unsigned i = 0; i < r.count; ++i) {
        const Line& line = g_lines[r.lines[i]];
        const int value = data->values[i] != 0 ? 1 : 0;
        set_level(r.lines[i], line.active_low ? !value : value, 0);
      }
      return 0;
    }
    default:
      ++g_stats.unknown_ioctls;
      return fail_errno(ENOTTY);
  }
}

void release(int fd) {
  auto it = g_fds.find(fd);
  if (it == g_fds.end()) return;
  for (unsigned i = 0; i < it->second.count; ++i) {
    Line& line = g_lines[it->second.lines[i]];
    if (line.owner == fd) {
      line.requested = false;
      line.owner = -1;
      line.output = false;
      line.active_low = false;
    }
  }
  g_fds.erase(it);
}

// Reads drive commands from the FIFO named by FAKE_GPIOCHIP_CONTROL (see the top of this file).
void control_thread(std::string path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (f == nullptr) return;
  unsigned line = 0;
  int level = 0;
  unsigned long long stamp = 0;
  char text[128];
  while (std::fgets(text, sizeof text, f) != nullptr) {
    if (std::sscanf(text, "%u %d %llu", &line, &level, &stamp) != 3 || line >= kFakeGpiochipLines) continue;
    std::lock_guard lock(g_mutex);
    set_level(line, level != 0 ? 1 : 0, stamp);
  }
  std::fclose(f);
}

void start_control() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* path = std::getenv("FAKE_GPIOCHIP_CONTROL");
    if (path != nullptr && *path != '\0') std::thread(control_thread, std::string(path)).detach();
  });
}

int open_chip() {
  start_control();
  std::lock_guard lock(g_mutex);
  const int fd = new_fd();
  g_fds[fd].kind = FdKind::chip;
  ++g_stats.opens;
  return fd;
}

int open_sysfs_dev() {
  const int fd = memfd_create("fake-gpiochip-dev", MFD_CLOEXEC);
  char text[32];
  const int n = std::snprintf(text, sizeof text, "%u:%u\n", kMajor, kMinor);
  [[maybe_unused]] const ssize_t w = write(fd, text, static_cast<std::size_t>(n));
  lseek(fd, 0, SEEK_SET);
  return fd;
}

void fake_stat(struct stat* buf) {
  std::memset(buf, 0, sizeof *buf);
  buf->st_mode = S_IFCHR | 0660;
  buf->st_rdev = makedev(kMajor, kMinor);
}

int open_common(const char* path, int flags, int mode, const char* next_name) {
  if (std::strcmp(path, kFakeGpiochipPath) == 0) return open_chip();
  if (std::strcmp(path, kSysfsDev) == 0) return open_sysfs_dev();
  return next_fn<OpenFn>(next_name)(path, flags, mode);
}

}  // namespace

extern "C" {

FakeGpiochipStats* fake_gpiochip_stats() {
  return &g_stats;
}
FakeGpiochipConfig* fake_gpiochip_config() {
  return &g_config;
}

int fake_gpiochip_drive(unsigned line, int level, std::uint64_t timestamp_ns) {
  std::lock_guard lock(g_mutex);
  if (line >= kFakeGpiochipLines) return -1;
  set_level(line, level != 0 ? 1 : 0, timestamp_ns);
  return 0;
}

int fake_gpiochip_pending(unsigned line) {
  std::lock_guard lock(g_mutex);
  if (line >= kFakeGpiochipLines || g_lines[line].owner < 0) return -1;
  auto it = g_fds.find(g_lines[line].owner);
  if (it == g_fds.end() || it->second.kind != FdKind::event) return -1;
  return static_cast<int>(it->second.fifo.size());
}

int open(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const int mode = (flags & (O_CREAT | O_TMPFILE)) != 0 ? va_arg(ap, int) : 0;
  va_end(ap);
  return open_common(path, flags, mode, "open");
}

int open64(const char* path, int flags, ...) {
  va_list ap;
  va_start(ap, flags);
  const int mode = (flags & (O_CREAT | O_TMPFILE)) != 0 ? va_arg(ap, int) : 0;
  va_end(ap);
  return open_common(path, flags, mode, "open64");
}

int stat(const char* path, struct stat* buf) noexcept {
  if (std::strcmp(path, kFakeGpiochipPath) == 0) {
    fake_stat(buf);
    return 0;
  }
  return next_fn<StatFn>("stat")(path, buf);
}

int lstat(const char* path, struct stat* buf) noexcept {
  if (std::strcmp(path, kFakeGpiochipPath) == 0) {
    fake_stat(buf);
    return 0;
  }
  return next_fn<StatFn>("lstat")(path, buf);
}

int access(const char* path, int mode) noexcept {
  if (std::strcmp(path, kSysfsDev) == 0 || std::strcmp(path, kFakeGpiochipPath) == 0) return 0;
  return next_fn<AccessFn>("access")(path, mode);
}

int close(int fd) {
  {
    std::lock_guard lock(g_mutex);
    release(fd);
  }
  return next_fn<CloseFn>("close")(fd);
}

ssize_t read(int fd, void* buf, size_t count) {
  static const auto next = next_fn<ReadFn>("read");
  std::unique_lock lock(g_mutex);
  auto it = g_fds.find(fd);
  if (it == g_fds.end() || it->second.kind != FdKind::event) {
    lock.unlock();
    return next(fd, buf, count);
  }
  ++g_stats.reads;
  if (count < sizeof(gpioevent_data)) return fail_errno(EINVAL);
  while (it->second.fifo.empty()) {
    // The kernel's event file is blocking (libgpiod 1.6 never sets O_NONBLOCK): wait for an event.
    lock.unlock();
    pollfd p{fd, POLLIN, 0};
    poll(&p, 1, -1);
    lock.lock();
    it = g_fds.find(fd);
    if (it == g_fds.end()) return fail_errno(EBADF);
  }
  Request& r = it->second;
  std::size_t done = 0;
  auto* out = static_cast<unsigned char*>(buf);
  while (!r.fifo.empty() && done + sizeof(gpioevent_data) <= count) {
    std::memcpy(out + done, &r.fifo.front(), sizeof(gpioevent_data));
    r.fifo.pop_front();
    done += sizeof(gpioevent_data);
    ++g_stats.events_read;
  }
  signal_ready(fd, !r.fifo.empty());
  return static_cast<ssize_t>(done);
}

int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  std::unique_lock lock(g_mutex);
  auto it = g_fds.find(fd);
  if (it == g_fds.end()) {
    lock.unlock();
    return next_fn<IoctlFn>("ioctl")(fd, request, arg);
  }
  ++g_stats.ioctls;
  if (arg == nullptr) return fail_errno(EFAULT);
  return it->second.kind == FdKind::chip ? chip_ioctl(request, arg) : request_ioctl(it->second, request, arg);
}

}  // extern "C"
