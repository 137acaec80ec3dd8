// An I/O fault injector for tests, loaded with LD_PRELOAD (docs/reliability.md "I/O faults"). It
// wraps write, pwrite, pread, read, fsync, fdatasync, ftruncate, close and rename; a wrapped call
// that matches the configuration fails with the configured errno instead of reaching the kernel
// (for close, the descriptor is closed first, as Linux does when close reports an error). Every other
// call passes through unchanged. Configuration, read once from the environment:
//
//   SIGNCOM_FAULT_CALL   which call: write, pwrite, pread, read, fsync, fdatasync, ftruncate, close
//                        or rename (unset: the shim does nothing)
//   SIGNCOM_FAULT_PATH   only calls on a file whose path contains this text (for rename: either
//                        path); the path of a descriptor is read from /proc/self/fd. Unset: any file
//   SIGNCOM_FAULT_NTH    the matching call, counted from 1, that fails first (default 1)
//   SIGNCOM_FAULT_COUNT  how many matching calls fail from there (default 1; 0: every later one)
//   SIGNCOM_FAULT_ERRNO  ENOSPC, EIO, EDQUOT, EINTR, EAGAIN or a number (default EIO)
//   SIGNCOM_FAULT_LOG    when set, one line per injected fault on stderr ("fault_io: ...")
//
// It checks how OUR code handles the errors the kernel documents for these calls; it models no
// file system.

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/types.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

enum class Call { none, write, pwrite, pread, read, fsync, fdatasync, ftruncate, close, rename };

struct Config {
  Call call = Call::none;
  const char* path = nullptr;
  long nth = 1;
  long count = 1;
  int error = EIO;
  bool log = false;
};

Call call_from(const char* s) {
  if (s == nullptr) return Call::none;
  struct Name {
    const char* name;
    Call call;
  };
  static const Name names[] = {
      {"write", Call::write},         {"pwrite", Call::pwrite}, {"pread", Call::pread},
      {"read", Call::read},           {"fsync", Call::fsync},   {"fdatasync", Call::fdatasync},
      {"ftruncate", Call::ftruncate}, {"close", Call::close},   {"rename", Call::rename}};
  for (const Name& n : names)
    if (std::strcmp(s, n.name) == 0) return n.call;
  return Call::none;
}

int errno_from(const char* s) {
  if (s == nullptr || *s == '\0') return EIO;
  if (std::strcmp(s, "ENOSPC") == 0) return ENOSPC;
  if (std::strcmp(s, "EIO") == 0) return EIO;
  if (std::strcmp(s, "EDQUOT") == 0) return EDQUOT;
  if (std::strcmp(s, "EINTR") == 0) return EINTR;
  if (std::strcmp(s, "EAGAIN") == 0) return EAGAIN;
  const long v = std::strtol(s, nullptr, 10);
  return v > 0 ? static_cast<int>(v) : EIO;
}

long long_from(const char* s, long fallback) {
  if (s == nullptr || *s == '\0') return fallback;
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  return end != s && v >= 0 ? v : fallback;
}

const Config& config() {
  static const Config c = [] {
    Config r;
    r.call = call_from(std::getenv("SIGNCOM_FAULT_CALL"));
    r.path = std::getenv("SIGNCOM_FAULT_PATH");
    if (r.path != nullptr && *r.path == '\0') r.path = nullptr;
    r.nth = long_from(std::getenv("SIGNCOM_FAULT_NTH"), 1);
    if (r.nth < 1) r.nth = 1;
    r.count = long_from(std::getenv("SIGNCOM_FAULT_COUNT"), 1);
    r.error = errno_from(std::getenv("SIGNCOM_FAULT_ERRNO"));
    r.log = std::getenv("SIGNCOM_FAULT_LOG") != nullptr;
    return r;
  }();
  return c;
}

std::atomic<long> g_matches{0};

// The path of `fd`, or an empty string (buf has `n` bytes).
void fd_path(int fd, char* buf, std::size_t n) {
  char link[64];
  std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t len = ::readlink(link, buf, n - 1);
  buf[len > 0 ? static_cast<std::size_t>(len) : 0] = '\0';
}

template <class Fn>
Fn next(const char* name) {
  return reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, name));
}

// The log bypasses the wrapped write, so that logging never counts as a call.
void log_fault(const char* what, const char* path, long occurrence, int error) {
  static const auto real_write = next<ssize_t (*)(int, const void*, size_t)>("write");
  char line[512];
  const int len = std::snprintf(line, sizeof line, "fault_io: %s #%ld on %s -> %s\n", what, occurrence,
                                path != nullptr ? path : "?", std::strerror(error));
  if (len > 0 && real_write != nullptr) {
    const ssize_t ignored = real_write(STDERR_FILENO, line, static_cast<std::size_t>(len));
    (void)ignored;
  }
}

// True when this call of kind `call` on `path_a` (or `path_b`) is one the configuration fails; then
// errno is set.
bool inject(Call call, const char* what, const char* path_a, const char* path_b = nullptr) {
  const Config& c = config();
  if (c.call != call) return false;
  if (c.path != nullptr) {
    const bool a = path_a != nullptr && std::strstr(path_a, c.path) != nullptr;
    const bool b = path_b != nullptr && std::strstr(path_b, c.path) != nullptr;
    if (!a && !b) return false;
  }
  const long k = g_matches.fetch_add(1) + 1;
  if (k < c.nth || (c.count != 0 && k >= c.nth + c.count)) return false;
  if (c.log) log_fault(what, path_a, k, c.error);
  errno = c.error;
  return true;
}

bool inject_fd(Call call, const char* what, int fd) {
  if (config().call != call) return false;
  char path[4096];
  fd_path(fd, path, sizeof path);
  return inject(call, what, path);
}

}  // namespace

extern "C" {

ssize_t write(int fd, const void* buf, size_t n) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t)>("write");
  if (inject_fd(Call::write, "write", fd)) return -1;
  return real(fd, buf, n);
}

ssize_t pwrite(int fd, const void* buf, size_t n, off_t at) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off_t)>("pwrite");
  if (inject_fd(Call::pwrite, "pwrite", fd)) return -1;
  return real(fd, buf, n, at);
}

ssize_t pwrite64(int fd, const void* buf, size_t n, off64_t at) {
  static const auto real = next<ssize_t (*)(int, const void*, size_t, off64_t)>("pwrite64");
  if (inject_fd(Call::pwrite, "pwrite", fd)) return -1;
  return real(fd, buf, n, at);
}

ssize_t read(int fd, void* buf, size_t n) {
  static const auto real = next<ssize_t (*)(int, void*, size_t)>("read");
  if (inject_fd(Call::read, "read", fd)) return -1;
  return real(fd, buf, n);
}

ssize_t pread(int fd, void* buf, size_t n, off_t at) {
  static const auto real = next<ssize_t (*)(int, void*, size_t, off_t)>("pread");
  if (inject_fd(Call::pread, "pread", fd)) return -1;
  return real(fd, buf, n, at);
}

ssize_t pread64(int fd, void* buf, size_t n, off64_t at) {
  static const auto real = next<ssize_t (*)(int, void*, size_t, off64_t)>("pread64");
  if (inject_fd(Call::pread, "pread", fd)) return -1;
  return real(fd, buf, n, at);
}

int fsync(int fd) {
  static const auto real = next<int (*)(int)>("fsync");
  if (inject_fd(Call::fsync, "fsync", fd)) return -1;
  return real(fd);
}

int fdatasync(int fd) {
  static const auto real = next<int (*)(int)>("fdatasync");
  if (inject_fd(Call::fdatasync, "fdatasync", fd)) return -1;
  return real(fd);
}

int ftruncate(int fd, off_t size) {
  static const auto real = next<int (*)(int, off_t)>("ftruncate");
  if (inject_fd(Call::ftruncate, "ftruncate", fd)) return -1;
  return real(fd, size);
}

int ftruncate64(int fd, off64_t size) {
  static const auto real = next<int (*)(int, off64_t)>("ftruncate64");
  if (inject_fd(Call::ftruncate, "ftruncate", fd)) return -1;
  return real(fd, size);
}

int close(int fd) {
  static const auto real = next<int (*)(int)>("close");
  if (inject_fd(Call::close, "close", fd)) {
    // Linux releases the descriptor even when close reports an error (close(2)).
    const int e = errno;
    real(fd);
    errno = e;
    return -1;
  }
  return real(fd);
}

int rename(const char* from, const char* to) {
  static const auto real = next<int (*)(const char*, const char*)>("rename");
  if (inject(Call::rename, "rename", from, to)) return -1;
  return real(from, to);
}

}  // extern "C"
