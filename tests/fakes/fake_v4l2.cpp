// A fake V4L2 capture device for tests, loaded with LD_PRELOAD. open(kFakeV4l2Path) returns an
// eventfd (readable while streaming with a buffer queued, so poll() works unmodified) whose ioctl()s
// model single-planar mmap capture as videodev2.h documents it: QUERYCAP, ENUM_FMT, G_FMT/S_FMT
// (sizes adjusted to the nearest of 640x480, 320x240, 160x120; an unknown pixel format becomes the
// first offered, never EINVAL), G_PARM/S_PARM, REQBUFS (2..8 buffers; 0 frees; EBUSY while
// streaming), QUERYBUF, mmap of the returned offsets, QBUF, DQBUF (EAGAIN when nothing is queued),
// STREAMON/STREAMOFF (which returns every buffer to the application). A queued buffer is filled
// when dequeued: frame k of a stream is stamped STREAMON time + k / fps with the configured clock
// flags, and holds the painted luminance as YUYV (U = V = 128) or as a baseline YCbCr JPEG made
// with libjpeg. It checks OUR USE of the uAPI, not a driver.
//
// Feed mode (FAKE_V4L2_FEED=FIFO): frames come from another process instead of the painter, as a
// camera watching a screen would capture them. The first open starts a thread reading records from
// that FIFO: u32 width, u32 height, i64 CLOCK_MONOTONIC stamp (little-endian), then width x height
// luminance bytes. Each record becomes one frame (scaled to the negotiated size by nearest
// neighbour), stamped with the record's time; DQBUF gives EAGAIN (and poll() waits) until one is
// pending; more than kMaxBuffers pending drops the oldest, which shows as a sequence gap.

#include <dlfcn.h>
#include <fcntl.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#include <linux/videodev2.h>

#include <cstddef>
#include <cstdio>

#include <jpeglib.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fake_v4l2.h"

namespace {

constexpr std::uint32_t kMaxBuffers = 8;
constexpr std::array<std::array<std::uint32_t, 2>, 3> kSizes{{{640, 480}, {320, 240}, {160, 120}}};

struct Buffer {
  std::size_t offset = 0;
  bool queued = false;
  std::uint32_t bytesused = 0;
};

struct Device {
  int fd = -1;
  int memfd = -1;
  std::uint8_t* memory = nullptr;  // the fake's own mapping of every buffer
  std::size_t buffer_size = 0;
  std::uint32_t count = 0;
  std::array<Buffer, kMaxBuffers> buffers{};
  v4l2_pix_format pix{};
  bool streaming = false;
  std::int64_t stream_start_ns = 0;
  std::uint32_t frame = 0;     // frames produced in this stream
  std::uint32_t sequence = 0;  // the next sequence number
  std::vector<std::uint8_t> luma;
};

struct FedFrame {
  std::uint32_t width = 0, height = 0;
  std::int64_t t_ns = 0;
  std::vector<std::uint8_t> luma;
};

std::recursive_mutex g_mutex;
bool g_feed = false;         // feed mode (FAKE_V4L2_FEED)
std::deque<FedFrame> g_fed;  // pending fed frames, oldest first
Device g_dev;
FakeV4l2Config g_config;
FakeV4l2Stats g_stats;

using OpenFn = int (*)(const char*, int, ...);
using CloseFn = int (*)(int);
using IoctlFn = int (*)(int, unsigned long, ...);
using MmapFn = void* (*)(void*, size_t, int, int, int, off_t);
using MunmapFn = int (*)(void*, size_t);
using ReadFn = ssize_t (*)(int, void*, size_t);

template <class Fn>
Fn next_fn(const char* name) {
  return reinterpret_cast<Fn>(dlsym(RTLD_NEXT, name));
}

std::int64_t monotonic() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

int fail_errno(int e) {
  ++g_stats.errors;
  errno = e;
  return -1;
}

void update_ready() {
  std::uint64_t value = 0;
  [[maybe_unused]] const ssize_t r = next_fn<ReadFn>("read")(g_dev.fd, &value, sizeof value);
  bool ready = false;
  for (std::uint32_t i = 0; i < g_dev.count; ++i) ready = ready || g_dev.buffers[i].queued;
  if (g_feed && g_fed.empty()) ready = false;
  if (g_dev.streaming && ready) {
    value = 1;
    [[maybe_unused]] const ssize_t w = write(g_dev.fd, &value, sizeof value);
  }
}

// The default pattern: mid-grey 40 with a 16x16 patch at (8, 8) that is bright (220) on frames
// 5..9, 15..19, ... and dark (40) otherwise.
void default_paint(std::uint32_t sequence, std::uint8_t* luma, std::uint32_t width, std::uint32_t height) {
  std::memset(luma, 40, std::size_t{width} * height);
  if ((sequence / 5) % 2 == 1) {
    for (std::uint32_t y = 8; y < 24 && y < height; ++y) {
      for (std::uint32_t x = 8; x < 24 && x < width; ++x) luma[std::size_t{y} * width + x] = 220;
    }
  }
}

std::uint32_t encode_jpeg(const std::uint8_t* luma, std::uint32_t w, std::uint32_t h, std::uint8_t* out,
                          std::size_t capacity) {
  jpeg_compress_struct cinfo{};
  jpeg_error_mgr err{};
  cinfo.err = jpeg_std_error(&err);
  jpeg_create_compress(&cinfo);
  unsigned char* mem = nullptr;
  unsigned long size = 0;
  jpeg_mem_dest(&cinfo, &mem, &size);
  cinfo.image_width = w;
  cinfo.image_height = h;
  cinfo.input_components = 3;
  cinfo.in_color_space = JCS_YCbCr;
  jpeg_set_defaults(&cinfo);
  jpeg_set_colorspace(&cinfo, JCS_YCbCr);
  jpeg_set_quality(&cinfo, g_config.jpeg_quality, TRUE);
  jpeg_start_compress(&cinfo, TRUE);
  std::vector<std::uint8_t> row(std::size_t{w} * 3);
  while (cinfo.next_scanline < h) {
    const std::uint8_t* src = luma + std::size_t{cinfo.next_scanline} * w;
    for (std::uint32_t x = 0; x < w; ++x) {
      row[3 * x] = src[x];
      row[3 * x + 1] = 128;
      row[3 * x + 2] = 128;
    }
    JSAMPROW p = row.data();
    jpeg_write_scanlines(&cinfo, &p, 1);
  }
  jpeg_finish_compress(&cinfo);
  jpeg_destroy_compress(&cinfo);
  std::uint32_t used = 0;
  if (size <= capacity) {
    std::memcpy(out, mem, size);
    used = static_cast<std::uint32_t>(size);
  }
  std::free(mem);
  return used;
}

void fill(std::uint32_t index, v4l2_buffer* buf) {
  const std::uint32_t w = g_dev.pix.width, h = g_dev.pix.height;
  g_dev.luma.resize(std::size_t{w} * h);
  const std::uint32_t seq = g_dev.sequence;
  std::int64_t fed_ns = -1;
  if (g_feed && !g_fed.empty()) {
    const FedFrame& f = g_fed.front();
    for (std::uint32_t y = 0; y < h; ++y)
      for (std::uint32_t x = 0; x < w; ++x)
        g_dev.luma[std::size_t{y} * w + x] =
            f.luma[std::size_t{y * f.height / h} * f.width + x * f.width / w];
    fed_ns = f.t_ns;
    g_fed.pop_front();
  } else {
    (g_config.paint != nullptr ? g_config.paint : default_paint)(seq, g_dev.luma.data(), w, h);
  }
  std::uint8_t* dst = g_dev.memory + g_dev.buffers[index].offset;
  std::uint32_t used = 0;
  if (g_dev.pix.pixelformat == V4L2_PIX_FMT_YUYV) {
    for (std::uint32_t y = 0; y < h; ++y) {
      for (std::uint32_t x = 0; x < w; ++x) {
        std::uint8_t* p = dst + std::size_t{y} * g_dev.pix.bytesperline + 2 * x;
        p[0] = g_dev.luma[std::size_t{y} * w + x];
        p[1] = 128;
      }
    }
    used = g_dev.pix.sizeimage;
  } else {
    used = encode_jpeg(g_dev.luma.data(), w, h, dst, g_dev.buffer_size);
  }
  const std::uint32_t fps = g_config.fps == 0 ? 30 : g_config.fps;
  const std::int64_t stamp =
      fed_ns >= 0 ? fed_ns : g_dev.stream_start_ns + std::int64_t{g_dev.frame} * 1'000'000'000 / fps;
  buf->bytesused = used;
  buf->flags =
      (g_config.timestamp_flags != 0 ? g_config.timestamp_flags
                                     : V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC | V4L2_BUF_FLAG_TSTAMP_SRC_EOF) |
      V4L2_BUF_FLAG_MAPPED | V4L2_BUF_FLAG_DONE;
  buf->field = V4L2_FIELD_NONE;
  buf->timestamp.tv_sec = stamp / 1'000'000'000;
  buf->timestamp.tv_usec = (stamp % 1'000'000'000) / 1000;
  buf->sequence = seq;
  ++g_dev.frame;
  g_dev.sequence += 1 + (g_config.skip_every != 0 && (seq + 1) % g_config.skip_every == 0 ? 1 : 0);
}

void query(std::uint32_t index, v4l2_buffer* buf) {
  const std::uint32_t type = buf->type;
  std::memset(buf, 0, sizeof *buf);
  buf->type = type;
  buf->index = index;
  buf->memory = V4L2_MEMORY_MMAP;
  buf->length = static_cast<std::uint32_t>(g_dev.buffer_size);
  buf->m.offset = static_cast<std::uint32_t>(g_dev.buffers[index].offset);
  buf->flags = V4L2_BUF_FLAG_MAPPED | (g_dev.buffers[index].queued ? V4L2_BUF_FLAG_QUEUED : 0);
}

void free_buffers() {
  if (g_dev.memory != nullptr) next_fn<MunmapFn>("munmap")(g_dev.memory, g_dev.buffer_size * g_dev.count);
  if (g_dev.memfd >= 0) next_fn<CloseFn>("close")(g_dev.memfd);
  g_dev.memory = nullptr;
  g_dev.memfd = -1;
  g_dev.count = 0;
  g_stats.buffers = 0;
}

bool offered(std::uint32_t fourcc) {
  return (fourcc == V4L2_PIX_FMT_YUYV && g_config.offer_yuyv) ||
         (fourcc == V4L2_PIX_FMT_MJPEG && g_config.offer_mjpeg);
}

void adjust_format(v4l2_pix_format* pix) {
  if (!offered(pix->pixelformat))
    pix->pixelformat = g_config.offer_yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
  std::uint32_t best = 0, best_cost = ~0u;
  for (std::uint32_t i = 0; i < kSizes.size(); ++i) {
    const auto dw = static_cast<std::int64_t>(kSizes[i][0]) - pix->width;
    const auto dh = static_cast<std::int64_t>(kSizes[i][1]) - pix->height;
    const auto cost = static_cast<std::uint32_t>((dw < 0 ? -dw : dw) + (dh < 0 ? -dh : dh));
    if (cost < best_cost) {
      best_cost = cost;
      best = i;
    }
  }
  pix->width = kSizes[best][0];
  pix->height = kSizes[best][1];
  pix->field = V4L2_FIELD_NONE;
  pix->colorspace = V4L2_COLORSPACE_SRGB;
  if (pix->pixelformat == V4L2_PIX_FMT_YUYV) {
    pix->bytesperline = pix->width * 2;
    pix->sizeimage = pix->bytesperline * pix->height;
  } else {
    pix->bytesperline = 0;
    pix->sizeimage = pix->width * pix->height;  // room for any JPEG at this size and quality
  }
}

int handle(unsigned long request, void* arg) {
  ++g_stats.ioctls;
  switch (request) {
    case VIDIOC_QUERYCAP: {
      auto* cap = static_cast<v4l2_capability*>(arg);
      std::memset(cap, 0, sizeof *cap);
      std::snprintf(reinterpret_cast<char*>(cap->driver), sizeof cap->driver, "signcom-fake");
      std::snprintf(reinterpret_cast<char*>(cap->card), sizeof cap->card, "Fake capture");
      std::snprintf(reinterpret_cast<char*>(cap->bus_info), sizeof cap->bus_info, "platform:fake");
      cap->version = (6u << 16) | (1u << 8);
      cap->device_caps = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
      cap->capabilities = cap->device_caps | V4L2_CAP_DEVICE_CAPS;
      return 0;
    }
    case VIDIOC_ENUM_FMT: {
      auto* desc = static_cast<v4l2_fmtdesc*>(arg);
      if (desc->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      std::array<std::uint32_t, 2> list{};
      std::uint32_t n = 0;
      if (g_config.offer_yuyv) list[n++] = V4L2_PIX_FMT_YUYV;
      if (g_config.offer_mjpeg) list[n++] = V4L2_PIX_FMT_MJPEG;
      if (desc->index >= n) return fail_errno(EINVAL);
      const std::uint32_t index = desc->index;
      std::memset(desc, 0, sizeof *desc);
      desc->index = index;
      desc->type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
      desc->pixelformat = list[index];
      desc->flags = list[index] == V4L2_PIX_FMT_MJPEG ? V4L2_FMT_FLAG_COMPRESSED : 0;
      std::snprintf(reinterpret_cast<char*>(desc->description), sizeof desc->description, "%s",
                    list[index] == V4L2_PIX_FMT_MJPEG ? "Motion-JPEG" : "YUYV 4:2:2");
      return 0;
    }
    case VIDIOC_G_FMT:
    case VIDIOC_S_FMT: {
      auto* fmt = static_cast<v4l2_format*>(arg);
      if (fmt->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      if (request == VIDIOC_S_FMT) {
        if (g_dev.count > 0 || g_dev.streaming) return fail_errno(EBUSY);
        adjust_format(&fmt->fmt.pix);
        g_dev.pix = fmt->fmt.pix;
        g_stats.last_pixelformat = g_dev.pix.pixelformat;
      } else {
        fmt->fmt.pix = g_dev.pix;
      }
      return 0;
    }
    case VIDIOC_G_PARM:
    case VIDIOC_S_PARM: {
      auto* parm = static_cast<v4l2_streamparm*>(arg);
      if (parm->type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      if (request == VIDIOC_S_PARM) {
        const v4l2_fract t = parm->parm.capture.timeperframe;
        if (t.numerator > 0 && t.denominator > 0) g_config.fps = std::max(1u, t.denominator / t.numerator);
      }
      std::memset(&parm->parm, 0, sizeof parm->parm);
      parm->parm.capture.capability = V4L2_CAP_TIMEPERFRAME;
      parm->parm.capture.timeperframe = {1, g_config.fps == 0 ? 30 : g_config.fps};
      return 0;
    }
    case VIDIOC_REQBUFS: {
      auto* req = static_cast<v4l2_requestbuffers*>(arg);
      if (req->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || req->memory != V4L2_MEMORY_MMAP)
        return fail_errno(EINVAL);
      if (g_dev.streaming) return fail_errno(EBUSY);
      free_buffers();
      if (req->count == 0) return 0;
      req->count = std::clamp(req->count, 2u, kMaxBuffers);
      const long page = sysconf(_SC_PAGESIZE);
      g_dev.buffer_size = (g_dev.pix.sizeimage + static_cast<std::size_t>(page) - 1) /
                          static_cast<std::size_t>(page) * static_cast<std::size_t>(page);
      g_dev.count = req->count;
      g_dev.memfd = memfd_create("fake-v4l2-buffers", MFD_CLOEXEC);
      if (ftruncate(g_dev.memfd, static_cast<off_t>(g_dev.buffer_size * g_dev.count)) != 0)
        return fail_errno(ENOMEM);
      g_dev.memory = static_cast<std::uint8_t*>(next_fn<MmapFn>("mmap")(
          nullptr, g_dev.buffer_size * g_dev.count, PROT_READ | PROT_WRITE, MAP_SHARED, g_dev.memfd, 0));
      for (std::uint32_t i = 0; i < g_dev.count; ++i) g_dev.buffers[i] = {i * g_dev.buffer_size, false, 0};
      g_stats.buffers = g_dev.count;
      return 0;
    }
    case VIDIOC_QUERYBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->index >= g_dev.count) return fail_errno(EINVAL);
      query(buf->index, buf);
      return 0;
    }
    case VIDIOC_QBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP ||
          buf->index >= g_dev.count || g_dev.buffers[buf->index].queued) {
        return fail_errno(EINVAL);
      }
      g_dev.buffers[buf->index].queued = true;
      ++g_stats.queued;
      update_ready();
      return 0;
    }
    case VIDIOC_DQBUF: {
      auto* buf = static_cast<v4l2_buffer*>(arg);
      if (buf->type != V4L2_BUF_TYPE_VIDEO_CAPTURE || buf->memory != V4L2_MEMORY_MMAP || !g_dev.streaming) {
        return fail_errno(EINVAL);
      }
      // Buffers are filled in queue order; the fake keeps it by taking the lowest queued index after
      // the last one dequeued.
      static std::uint32_t next = 0;
      for (std::uint32_t k = 0; k < g_dev.count; ++k) {
        const std::uint32_t i = (next + k) % g_dev.count;
        if (!g_dev.buffers[i].queued) continue;
        if (g_feed && g_fed.empty()) break;
        g_dev.buffers[i].queued = false;
        query(i, buf);
        fill(i, buf);
        next = (i + 1) % g_dev.count;
        ++g_stats.dequeued;
        update_ready();
        return 0;
      }
      return fail_errno(EAGAIN);
    }
    case VIDIOC_STREAMON:
    case VIDIOC_STREAMOFF: {
      const int type = *static_cast<int*>(arg);
      if (type != V4L2_BUF_TYPE_VIDEO_CAPTURE) return fail_errno(EINVAL);
      if (request == VIDIOC_STREAMON) {
        if (g_dev.count == 0) return fail_errno(EINVAL);
        if (!g_dev.streaming) {
          g_dev.streaming = true;
          g_dev.stream_start_ns = monotonic();
          g_dev.frame = 0;
          ++g_stats.streamon;
        }
      } else {
        g_dev.streaming = false;
        for (std::uint32_t i = 0; i < g_dev.count; ++i) g_dev.buffers[i].queued = false;
        ++g_stats.streamoff;
      }
      update_ready();
      return 0;
    }
    default:
      ++g_stats.unknown_ioctls;
      return fail_errno(ENOTTY);
  }
}

bool read_all(std::FILE* f, void* out, std::size_t n) {
  return std::fread(out, 1, n, f) == n;
}

// Feed mode: reads fed frames until EOF (see the top of this file).
void feed_thread(std::string path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return;
  for (;;) {
    FedFrame frame;
    if (!read_all(f, &frame.width, 4) || !read_all(f, &frame.height, 4) || !read_all(f, &frame.t_ns, 8))
      break;
    if (frame.width == 0 || frame.height == 0 || frame.width > 4096 || frame.height > 4096) break;
    frame.luma.resize(std::size_t{frame.width} * frame.height);
    if (!read_all(f, frame.luma.data(), frame.luma.size())) break;
    std::lock_guard lock(g_mutex);
    if (!g_dev.streaming) continue;
    if (g_fed.size() >= kMaxBuffers) {
      g_fed.pop_front();
      ++g_dev.sequence;  // a frame the "camera" missed
    }
    g_fed.push_back(std::move(frame));
    if (g_dev.fd >= 0) update_ready();
  }
  std::fclose(f);
}

void start_feed() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* path = std::getenv("FAKE_V4L2_FEED");
    if (path == nullptr || *path == '\0') return;
    g_feed = true;
    std::thread(feed_thread, std::string(path)).detach();
  });
}

int open_fake() {
  start_feed();
  std::lock_guard lock(g_mutex);
  if (g_dev.fd >= 0) {
    errno = EBUSY;
    return -1;
  }
  g_dev = Device{};
  g_dev.pix.pixelformat = g_config.offer_yuyv ? V4L2_PIX_FMT_YUYV : V4L2_PIX_FMT_MJPEG;
  g_dev.pix.width = 640;
  g_dev.pix.height = 480;
  adjust_format(&g_dev.pix);
  g_dev.fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  ++g_stats.opens;
  return g_dev.fd;
}

int open_common(const char* path, int flags, int mode, const char* name) {
  if (std::strcmp(path, kFakeV4l2Path) == 0) return open_fake();
  return next_fn<OpenFn>(name)(path, flags, mode);
}

void* map_common(void* addr, size_t length, int prot, int flags, int fd, off_t offset, const char* name) {
  {
    std::lock_guard lock(g_mutex);
    if (fd >= 0 && fd == g_dev.fd) {
      const auto off = static_cast<std::size_t>(offset);
      bool ok = false;
      for (std::uint32_t i = 0; i < g_dev.count; ++i)
        ok = ok || (g_dev.buffers[i].offset == off && length <= g_dev.buffer_size);
      if (!ok || (flags & MAP_SHARED) == 0) {
        fail_errno(EINVAL);
        return MAP_FAILED;
      }
      ++g_stats.maps;
      return next_fn<MmapFn>("mmap")(addr, length, prot, flags, g_dev.memfd, offset);
    }
  }
  return next_fn<MmapFn>(name)(addr, length, prot, flags, fd, offset);
}

}  // namespace

extern "C" {

FakeV4l2Config* fake_v4l2_config() {
  return &g_config;
}
FakeV4l2Stats* fake_v4l2_stats() {
  return &g_stats;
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

void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset) noexcept {
  return map_common(addr, length, prot, flags, fd, offset, "mmap");
}

void* mmap64(void* addr, size_t length, int prot, int flags, int fd, off_t offset) noexcept {
  return map_common(addr, length, prot, flags, fd, offset, "mmap64");
}

int munmap(void* addr, size_t length) noexcept {
  {
    std::lock_guard lock(g_mutex);
    if (g_dev.fd >= 0) ++g_stats.unmaps;  // counted while the fake is open (the app's buffer unmaps)
  }
  return next_fn<MunmapFn>("munmap")(addr, length);
}

int close(int fd) {
  {
    std::lock_guard lock(g_mutex);
    if (fd >= 0 && fd == g_dev.fd) {
      g_dev.streaming = false;
      free_buffers();
      g_dev.fd = -1;
    }
  }
  return next_fn<CloseFn>("close")(fd);
}

int ioctl(int fd, unsigned long request, ...) noexcept {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  {
    std::lock_guard lock(g_mutex);
    if (fd >= 0 && fd == g_dev.fd) {
      if (arg == nullptr) return fail_errno(EFAULT);
      return handle(request, arg);
    }
  }
  return next_fn<IoctlFn>("ioctl")(fd, request, arg);
}

}  // extern "C"
