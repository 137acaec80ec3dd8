// A fake DRM/KMS device for tests, loaded with LD_PRELOAD: open("/dev/dri/card0") returns the read
// end of a pipe, ioctl() on it models the kernel's KMS uAPI (as documented in drm_mode.h and the
// kernel's drm_mode_atomic_ioctl checks), and page-flip events are written into the pipe so that
// poll() and read() (libdrm's drmHandleEvent) work unmodified. It checks OUR USE of the uAPI: the
// calls, their arguments and their order, not a display. Modelled: SET_CLIENT_CAP, GET_CAP,
// GETRESOURCES, GETCONNECTOR, GETENCODER, GETCRTC, GETPLANERESOURCES, GETPLANE, OBJ_GETPROPERTIES,
// GETPROPERTY, CREATEPROPBLOB, DESTROYPROPBLOB, ADDFB2, RMFB, ATOMIC (TEST_ONLY, ALLOW_MODESET,
// NONBLOCK, PAGE_FLIP_EVENT), SETCRTC, PAGE_FLIP. Not modelled: dumb buffers and mmap (GBM does
// not run over this fake; the KMS backend keeps GBM apart from KmsOutput for that reason).
//
// One device (connector 51 connected, encoder 61, CRTC 41, primary plane 31), modes 640x480
// (preferred) and 320x240 at 60 Hz. Flips complete at once (events one 60 Hz period apart) or on a
// simulated vblank schedule (FakeDrmConfig::vblank_period_ns): then a flip completes at the first
// vblank after it was queued and a thread of the fake writes its event at that time, with the
// vblank's CLOCK_MONOTONIC time and count (drm_event_vblank::sequence) and the flip's user_data, as
// the kernel does. Every completed flip is logged (fake_drm_flip_log). Errors follow the kernel:
// EINVAL for unknown objects/properties, a modeset without ALLOW_MODESET or TEST_ONLY with
// PAGE_FLIP_EVENT; EBUSY for a flip while one is queued and not yet completed. A mutex serialises
// the ioctls and the vblank thread.

#include <dlfcn.h>
#include <fcntl.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include <drm.h>
#include <drm_fourcc.h>
#include <drm_mode.h>

#include "fake_drm.h"

namespace {

constexpr std::uint64_t kPlaneTypePrimary = 1;  // DRM_PLANE_TYPE_PRIMARY (xf86drmMode.h)
constexpr std::uint32_t kConnector = 51, kEncoder = 61, kCrtc = 41, kPlane = 31;
enum Prop : std::uint32_t {
  kConnCrtcId = 201,
  kMode = 202,
  kActive = 203,
  kType = 204,
  kFbId = 205,
  kPlaneCrtcId = 206,
  kSrcX = 207,
  kSrcY,
  kSrcW,
  kSrcH,
  kCrtcX = 211,
  kCrtcY,
  kCrtcW,
  kCrtcH
};

constexpr std::int64_t kImmediatePeriodNs = 16666667;  // the spacing of event times without a schedule

// A flip queued and not yet completed (only on a vblank schedule).
struct PendingFlip {
  std::uint32_t fb = 0;
  std::uint64_t user_data = 0;
  bool event = false;
  std::int64_t queued_ns = 0;
  std::int64_t vblank_ns = 0;  // when it completes
  std::uint32_t sequence = 0;  // the count of that vblank
};

struct Device {
  int read_fd = -1;
  int write_fd = -1;
  bool universal_planes = false;
  bool atomic = false;
  std::map<std::uint32_t, std::vector<std::uint8_t>> blobs;
  std::map<std::uint32_t, drm_mode_fb_cmd2> fbs;
  std::map<std::uint32_t, std::uint64_t> state;  // property id -> value (all objects' ids are distinct)
  std::uint32_t next_blob = 301;
  std::uint32_t next_fb = 401;
  std::uint32_t sequence = 0;
  std::int64_t last_flip_ns = 0;
  std::int64_t epoch_ns = 0;  // the last modeset: vblank 0 of the schedule
  std::optional<PendingFlip> pending;
};

std::mutex g_mutex;  // guards everything below
std::condition_variable g_vblank_cv;
std::thread g_vblank_thread;
bool g_vblank_stop = false;
Device g_dev;
FakeDrmStats g_stats;
FakeDrmConfig g_config;
FakeDrmFlipLog g_flip_log;

std::int64_t now_ns() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1000000000 + now.tv_nsec;
}

using IoctlFn = int (*)(int, unsigned long, ...);
using OpenFn = int (*)(const char*, int, ...);
using CloseFn = int (*)(int);

IoctlFn real_ioctl() {
  return reinterpret_cast<IoctlFn>(dlsym(RTLD_NEXT, "ioctl"));
}

drm_mode_modeinfo make_mode(std::uint16_t w, std::uint16_t h, bool preferred) {
  drm_mode_modeinfo m{};
  m.hdisplay = w;
  m.hsync_start = static_cast<std::uint16_t>(w + 16);
  m.hsync_end = static_cast<std::uint16_t>(w + 112);
  m.htotal = static_cast<std::uint16_t>(w + 160);
  m.vdisplay = h;
  m.vsync_start = static_cast<std::uint16_t>(h + 10);
  m.vsync_end = static_cast<std::uint16_t>(h + 12);
  m.vtotal = static_cast<std::uint16_t>(h + 45);
  m.vrefresh = 60;
  m.clock = static_cast<std::uint32_t>(m.htotal) * m.vtotal * 60 / 1000;
  m.type = DRM_MODE_TYPE_DRIVER | (preferred ? DRM_MODE_TYPE_PREFERRED : 0u);
  std::snprintf(m.name, sizeof(m.name), "%ux%u", w, h);
  return m;
}

const drm_mode_modeinfo kModes[2] = {make_mode(640, 480, true), make_mode(320, 240, false)};

template <class T>
void copy_out(std::uint64_t ptr, std::uint32_t capacity, const T* src, std::uint32_t count) {
  if (ptr == 0) return;
  std::memcpy(reinterpret_cast<void*>(static_cast<std::uintptr_t>(ptr)), src,
              sizeof(T) * std::min(capacity, count));
}

int fail(int err) {
  ++g_stats.errors;
  errno = err;
  return -1;
}

bool flip_in_flight() {
  return g_dev.pending.has_value();
}

// Completes a flip at `t_ns` (its vblank) with vblank count `sequence`: logs it, then writes its
// event if it asked for one, so that a reader who has the event finds the flip in the log.
void complete_flip(const PendingFlip& f, std::int64_t t_ns, std::uint32_t sequence) {
  const std::int64_t t_us = t_ns / 1000;
  g_dev.last_flip_ns = t_ns;
  if (g_flip_log.count < FakeDrmFlipLog::kCapacity) {
    g_flip_log.flips[g_flip_log.count] = FakeDrmFlip{f.fb, sequence, f.user_data, f.queued_ns, t_us * 1000};
  }
  ++g_flip_log.count;
  if (!f.event) return;
  drm_event_vblank ev{};
  ev.base.type = DRM_EVENT_FLIP_COMPLETE;
  ev.base.length = sizeof(ev);
  ev.user_data = f.user_data;
  ev.tv_sec = static_cast<std::uint32_t>(t_us / 1000000);
  ev.tv_usec = static_cast<std::uint32_t>(t_us % 1000000);
  ev.sequence = sequence;
  ev.crtc_id = kCrtc;
  ++g_stats.flip_events;
  if (write(g_dev.write_fd, &ev, sizeof(ev)) != static_cast<ssize_t>(sizeof(ev))) ++g_stats.errors;
}

// The vblank thread: completes the pending flip at its vblank. Runs with g_mutex held except while
// it sleeps.
void run_vblanks() {
  std::unique_lock lock(g_mutex);
  for (;;) {
    g_vblank_cv.wait(lock, [] { return g_vblank_stop || g_dev.pending.has_value(); });
    if (g_vblank_stop) return;
    const std::int64_t at = g_dev.pending->vblank_ns;
    lock.unlock();
    const timespec ts{static_cast<time_t>(at / 1000000000), static_cast<long>(at % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    lock.lock();
    if (g_vblank_stop) return;
    if (g_dev.pending && g_dev.pending->vblank_ns == at) {
      const PendingFlip f = *g_dev.pending;
      g_dev.pending.reset();
      complete_flip(f, f.vblank_ns, f.sequence);
    }
  }
}

void stop_vblanks(std::unique_lock<std::mutex>& lock) {
  if (!g_vblank_thread.joinable()) return;
  g_vblank_stop = true;
  g_vblank_cv.notify_all();
  lock.unlock();
  g_vblank_thread.join();
  lock.lock();
  g_vblank_stop = false;
}

// Stops the vblank thread at exit when a test left the device open.
struct VblankThreadStopper {
  ~VblankThreadStopper() {
    std::unique_lock lock(g_mutex);
    stop_vblanks(lock);
  }
} g_vblank_thread_stopper;

// A flip to `fb` accepted by the device: completed now, or at the next vblank of the schedule.
void queue_flip(std::uint32_t fb, std::uint64_t user_data, bool event) {
  const std::int64_t now = now_ns();
  PendingFlip f{fb, user_data, event, now, 0, 0};
  const std::int64_t period = g_config.vblank_period_ns;
  if (period <= 0) {
    std::int64_t t = now;
    if (g_dev.last_flip_ns != 0 && t < g_dev.last_flip_ns + kImmediatePeriodNs) {
      t = g_dev.last_flip_ns + kImmediatePeriodNs;
    }
    complete_flip(f, t, ++g_dev.sequence);
    return;
  }
  const std::int64_t k = (now - g_dev.epoch_ns) / period + 1;
  f.vblank_ns = g_dev.epoch_ns + k * period;
  f.sequence = static_cast<std::uint32_t>(k);
  g_dev.pending = f;
  if (!g_vblank_thread.joinable()) g_vblank_thread = std::thread(run_vblanks);
  g_vblank_cv.notify_all();
}

// Which object a property belongs to.
std::uint32_t owner(std::uint32_t prop) {
  if (prop == kConnCrtcId) return kConnector;
  if (prop == kMode || prop == kActive) return kCrtc;
  if (prop >= kType && prop <= kCrtcH) return kPlane;
  return 0;
}

const char* prop_name(std::uint32_t prop) {
  switch (prop) {
    case kConnCrtcId:
      return "CRTC_ID";
    case kMode:
      return "MODE_ID";
    case kActive:
      return "ACTIVE";
    case kType:
      return "type";
    case kFbId:
      return "FB_ID";
    case kPlaneCrtcId:
      return "CRTC_ID";
    case kSrcX:
      return "SRC_X";
    case kSrcY:
      return "SRC_Y";
    case kSrcW:
      return "SRC_W";
    case kSrcH:
      return "SRC_H";
    case kCrtcX:
      return "CRTC_X";
    case kCrtcY:
      return "CRTC_Y";
    case kCrtcW:
      return "CRTC_W";
    case kCrtcH:
      return "CRTC_H";
    default:
      return nullptr;
  }
}

int object_properties(drm_mode_obj_get_properties* a) {
  std::vector<std::uint32_t> ids;
  if (a->obj_id == kConnector && a->obj_type == DRM_MODE_OBJECT_CONNECTOR)
    ids = {kConnCrtcId};
  else if (a->obj_id == kCrtc && a->obj_type == DRM_MODE_OBJECT_CRTC)
    ids = {kMode, kActive};
  else if (a->obj_id == kPlane && a->obj_type == DRM_MODE_OBJECT_PLANE)
    for (std::uint32_t p = kType; p <= kCrtcH; ++p) ids.push_back(p);
  else
    return fail(ENOENT);
  if (!g_dev.atomic) {  // without the atomic cap the kernel hides atomic-only properties
    std::vector<std::uint32_t> visible;
    for (std::uint32_t p : ids)
      if (p == kType) visible.push_back(p);
    ids = visible;
  }
  std::vector<std::uint64_t> values;
  for (std::uint32_t p : ids) values.push_back(p == kType ? kPlaneTypePrimary : g_dev.state[p]);
  copy_out(a->props_ptr, a->count_props, ids.data(), static_cast<std::uint32_t>(ids.size()));
  copy_out(a->prop_values_ptr, a->count_props, values.data(), static_cast<std::uint32_t>(values.size()));
  a->count_props = static_cast<std::uint32_t>(ids.size());
  return 0;
}

int atomic(drm_mode_atomic* a) {
  const std::uint32_t known = DRM_MODE_ATOMIC_TEST_ONLY | DRM_MODE_ATOMIC_NONBLOCK |
                              DRM_MODE_ATOMIC_ALLOW_MODESET | DRM_MODE_PAGE_FLIP_EVENT;
  if (!g_dev.atomic || (a->flags & ~known) != 0) return fail(EINVAL);
  if ((a->flags & DRM_MODE_ATOMIC_TEST_ONLY) && (a->flags & DRM_MODE_PAGE_FLIP_EVENT)) return fail(EINVAL);
  const auto* objs = reinterpret_cast<const std::uint32_t*>(static_cast<std::uintptr_t>(a->objs_ptr));
  const auto* counts =
      reinterpret_cast<const std::uint32_t*>(static_cast<std::uintptr_t>(a->count_props_ptr));
  const auto* props = reinterpret_cast<const std::uint32_t*>(static_cast<std::uintptr_t>(a->props_ptr));
  const auto* values =
      reinterpret_cast<const std::uint64_t*>(static_cast<std::uintptr_t>(a->prop_values_ptr));
  std::map<std::uint32_t, std::uint64_t> next = g_dev.state;
  std::size_t k = 0;
  for (std::uint32_t o = 0; o < a->count_objs; ++o) {
    for (std::uint32_t i = 0; i < counts[o]; ++i, ++k) {
      if (owner(props[k]) != objs[o] || props[k] == kType) return fail(EINVAL);
      next[props[k]] = values[k];
    }
  }
  const bool modeset = next[kConnCrtcId] != g_dev.state[kConnCrtcId] || next[kMode] != g_dev.state[kMode] ||
                       next[kActive] != g_dev.state[kActive];
  if (modeset && !(a->flags & DRM_MODE_ATOMIC_ALLOW_MODESET)) return fail(EINVAL);
  if (next[kActive] != 0) {
    const auto blob = g_dev.blobs.find(static_cast<std::uint32_t>(next[kMode]));
    if (blob == g_dev.blobs.end() || blob->second.size() != sizeof(drm_mode_modeinfo)) return fail(EINVAL);
    if (next[kConnCrtcId] != kCrtc) return fail(EINVAL);
    drm_mode_modeinfo mode;
    std::memcpy(&mode, blob->second.data(), sizeof(mode));
    const auto fb = g_dev.fbs.find(static_cast<std::uint32_t>(next[kFbId]));
    if (fb == g_dev.fbs.end() || next[kPlaneCrtcId] != kCrtc) return fail(EINVAL);
    if ((next[kSrcW] >> 16) > fb->second.width || (next[kSrcH] >> 16) > fb->second.height)
      return fail(ENOSPC);
    if (next[kCrtcW] != mode.hdisplay || next[kCrtcH] != mode.vdisplay) return fail(EINVAL);  // no scaling
  } else if (a->flags & DRM_MODE_PAGE_FLIP_EVENT) {
    return fail(EINVAL);
  }
  if (!(a->flags & DRM_MODE_ATOMIC_TEST_ONLY) && flip_in_flight()) {
    ++g_stats.busy;
    return fail(EBUSY);
  }
  if (a->flags & DRM_MODE_ATOMIC_TEST_ONLY) {
    if (g_config.refuse_test_only) return fail(EINVAL);
    ++g_stats.atomic_test_only;
    return 0;
  }
  g_dev.state = next;
  ++g_stats.atomic_commits;
  const bool event = (a->flags & DRM_MODE_PAGE_FLIP_EVENT) != 0;
  if (modeset) {
    ++g_stats.modesets;
    g_dev.epoch_ns = now_ns();
  }
  if (!modeset || event) queue_flip(static_cast<std::uint32_t>(next[kFbId]), a->user_data, event);
  return 0;
}

int handle(unsigned long request, void* arg) {
  ++g_stats.ioctls;
  switch (request) {
    case DRM_IOCTL_SET_CLIENT_CAP: {
      auto* c = static_cast<drm_set_client_cap*>(arg);
      if (c->capability == DRM_CLIENT_CAP_UNIVERSAL_PLANES) {
        g_dev.universal_planes = c->value != 0;
        return 0;
      }
      if (c->capability == DRM_CLIENT_CAP_ATOMIC) {
        if (g_config.no_atomic) return fail(EOPNOTSUPP);
        g_dev.atomic = c->value != 0;
        g_dev.universal_planes = g_dev.universal_planes || g_dev.atomic;
        return 0;
      }
      return fail(EINVAL);
    }
    case DRM_IOCTL_GET_CAP: {
      auto* c = static_cast<drm_get_cap*>(arg);
      if (c->capability == DRM_CAP_TIMESTAMP_MONOTONIC || c->capability == DRM_CAP_DUMB_BUFFER) {
        c->value = 1;
        return 0;
      }
      return fail(EINVAL);
    }
    case DRM_IOCTL_MODE_GETRESOURCES: {
      auto* r = static_cast<drm_mode_card_res*>(arg);
      const std::uint32_t crtcs[] = {kCrtc}, conns[] = {kConnector}, encs[] = {kEncoder};
      copy_out(r->crtc_id_ptr, r->count_crtcs, crtcs, 1);
      copy_out(r->connector_id_ptr, r->count_connectors, conns, 1);
      copy_out(r->encoder_id_ptr, r->count_encoders, encs, 1);
      r->count_fbs = 0;
      r->count_crtcs = r->count_connectors = r->count_encoders = 1;
      r->min_width = r->min_height = 1;
      r->max_width = r->max_height = 8192;
      return 0;
    }
    case DRM_IOCTL_MODE_GETCONNECTOR: {
      auto* c = static_cast<drm_mode_get_connector*>(arg);
      if (c->connector_id != kConnector) return fail(ENOENT);
      const std::uint32_t encs[] = {kEncoder};
      const std::uint32_t props[] = {kConnCrtcId};
      const std::uint64_t values[] = {g_dev.state[kConnCrtcId]};
      copy_out(c->encoders_ptr, c->count_encoders, encs, 1);
      copy_out(c->modes_ptr, c->count_modes, kModes, 2);
      copy_out(c->props_ptr, c->count_props, props, 1);
      copy_out(c->prop_values_ptr, c->count_props, values, 1);
      c->count_encoders = 1;
      c->count_modes = 2;
      c->count_props = 1;
      c->encoder_id = g_dev.state[kConnCrtcId] != 0 ? kEncoder : 0;
      c->connector_type = DRM_MODE_CONNECTOR_HDMIA;
      c->connector_type_id = 1;
      c->connection = 1;  // connected
      c->mm_width = 520;
      c->mm_height = 290;
      c->subpixel = 0;
      return 0;
    }
    case DRM_IOCTL_MODE_GETENCODER: {
      auto* e = static_cast<drm_mode_get_encoder*>(arg);
      if (e->encoder_id != kEncoder) return fail(ENOENT);
      e->encoder_type = DRM_MODE_ENCODER_TMDS;
      e->crtc_id = g_dev.state[kConnCrtcId] != 0 ? kCrtc : 0;
      e->possible_crtcs = 1;
      e->possible_clones = 0;
      return 0;
    }
    case DRM_IOCTL_MODE_GETCRTC: {
      auto* c = static_cast<drm_mode_crtc*>(arg);
      if (c->crtc_id != kCrtc) return fail(ENOENT);
      c->fb_id = static_cast<std::uint32_t>(g_dev.state[kFbId]);
      c->mode_valid = g_dev.state[kActive] != 0 ? 1 : 0;
      return 0;
    }
    case DRM_IOCTL_MODE_GETPLANERESOURCES: {
      auto* p = static_cast<drm_mode_get_plane_res*>(arg);
      const std::uint32_t planes[] = {kPlane};
      const std::uint32_t n = g_dev.universal_planes ? 1 : 0;  // the primary is hidden without the cap
      copy_out(p->plane_id_ptr, p->count_planes, planes, n);
      p->count_planes = n;
      return 0;
    }
    case DRM_IOCTL_MODE_GETPLANE: {
      auto* p = static_cast<drm_mode_get_plane*>(arg);
      if (p->plane_id != kPlane) return fail(ENOENT);
      const std::uint32_t formats[] = {DRM_FORMAT_XRGB8888, DRM_FORMAT_ARGB8888};
      copy_out(p->format_type_ptr, p->count_format_types, formats, 2);
      p->count_format_types = 2;
      p->crtc_id = g_dev.state[kPlaneCrtcId] != 0 ? kCrtc : 0;
      p->fb_id = static_cast<std::uint32_t>(g_dev.state[kFbId]);
      p->possible_crtcs = 1;
      p->gamma_size = 0;
      return 0;
    }
    case DRM_IOCTL_MODE_OBJ_GETPROPERTIES:
      return object_properties(static_cast<drm_mode_obj_get_properties*>(arg));
    case DRM_IOCTL_MODE_GETPROPERTY: {
      auto* p = static_cast<drm_mode_get_property*>(arg);
      const char* name = prop_name(p->prop_id);
      if (name == nullptr) return fail(ENOENT);
      std::memset(p->name, 0, sizeof(p->name));
      std::strncpy(p->name, name, sizeof(p->name) - 1);
      p->flags = p->prop_id == kType     ? (DRM_MODE_PROP_ENUM | DRM_MODE_PROP_IMMUTABLE)
                 : (p->prop_id == kMode) ? DRM_MODE_PROP_BLOB
                 : (p->prop_id == kFbId || p->prop_id == kPlaneCrtcId || p->prop_id == kConnCrtcId)
                     ? DRM_MODE_PROP_OBJECT
                     : DRM_MODE_PROP_RANGE;
      p->count_values = 0;
      p->count_enum_blobs = 0;
      return 0;
    }
    case DRM_IOCTL_MODE_CREATEPROPBLOB: {
      auto* b = static_cast<drm_mode_create_blob*>(arg);
      if (b->length == 0 || b->length > 4096 || b->data == 0) return fail(EINVAL);
      const auto* src = reinterpret_cast<const std::uint8_t*>(static_cast<std::uintptr_t>(b->data));
      b->blob_id = g_dev.next_blob++;
      g_dev.blobs[b->blob_id] = std::vector<std::uint8_t>(src, src + b->length);
      return 0;
    }
    case DRM_IOCTL_MODE_DESTROYPROPBLOB: {
      auto* b = static_cast<drm_mode_destroy_blob*>(arg);
      return g_dev.blobs.erase(b->blob_id) == 1 ? 0 : fail(ENOENT);
    }
    case DRM_IOCTL_MODE_ADDFB2: {
      auto* f = static_cast<drm_mode_fb_cmd2*>(arg);
      if (f->width == 0 || f->height == 0 || f->width > 8192 || f->height > 8192 || f->handles[0] == 0 ||
          f->pitches[0] < f->width * 4 ||
          (f->pixel_format != DRM_FORMAT_XRGB8888 && f->pixel_format != DRM_FORMAT_ARGB8888)) {
        return fail(EINVAL);
      }
      f->fb_id = g_dev.next_fb++;
      g_dev.fbs[f->fb_id] = *f;
      ++g_stats.framebuffers;
      return 0;
    }
    case DRM_IOCTL_MODE_RMFB: {
      const std::uint32_t fb = *static_cast<std::uint32_t*>(arg);
      return g_dev.fbs.erase(fb) == 1 ? 0 : fail(ENOENT);
    }
    case DRM_IOCTL_MODE_ATOMIC:
      return atomic(static_cast<drm_mode_atomic*>(arg));
    case DRM_IOCTL_MODE_SETCRTC: {
      auto* c = static_cast<drm_mode_crtc*>(arg);
      if (c->crtc_id != kCrtc || g_dev.fbs.count(c->fb_id) == 0 || c->count_connectors != 1 || !c->mode_valid)
        return fail(EINVAL);
      const auto* conns =
          reinterpret_cast<const std::uint32_t*>(static_cast<std::uintptr_t>(c->set_connectors_ptr));
      if (conns == nullptr || conns[0] != kConnector) return fail(EINVAL);
      g_dev.state[kFbId] = c->fb_id;
      g_dev.state[kActive] = 1;
      g_dev.state[kConnCrtcId] = kCrtc;
      g_dev.state[kPlaneCrtcId] = kCrtc;
      ++g_stats.legacy_setcrtc;
      ++g_stats.modesets;
      g_dev.epoch_ns = now_ns();
      return 0;
    }
    case DRM_IOCTL_MODE_PAGE_FLIP: {
      auto* f = static_cast<drm_mode_crtc_page_flip*>(arg);
      if (f->crtc_id != kCrtc || g_dev.fbs.count(f->fb_id) == 0 || g_dev.state[kActive] == 0)
        return fail(EINVAL);
      if (flip_in_flight()) {
        ++g_stats.busy;
        return fail(EBUSY);
      }
      g_dev.state[kFbId] = f->fb_id;
      ++g_stats.legacy_page_flips;
      queue_flip(f->fb_id, f->user_data, (f->flags & DRM_MODE_PAGE_FLIP_EVENT) != 0);
      return 0;
    }
    default:
      ++g_stats.unknown_ioctls;
      errno = ENOTTY;
      return -1;
  }
}

int open_fake() {
  std::unique_lock lock(g_mutex);
  stop_vblanks(lock);
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return -1;
  g_dev = Device{};
  g_flip_log.count = 0;
  g_dev.read_fd = fds[0];
  g_dev.write_fd = fds[1];
  ++g_stats.opens;
  return fds[0];
}

}  // namespace

extern "C" {

FakeDrmStats* fake_drm_stats() {
  return &g_stats;
}
FakeDrmConfig* fake_drm_config() {
  return &g_config;
}
const FakeDrmFlipLog* fake_drm_flip_log() {
  return &g_flip_log;
}

int open(const char* path, int flags, ...) {
  if (std::strcmp(path, kFakeDrmPath) == 0) return open_fake();
  va_list ap;
  va_start(ap, flags);
  const int mode = (flags & (O_CREAT | O_TMPFILE)) != 0 ? va_arg(ap, int) : 0;
  va_end(ap);
  static const auto next = reinterpret_cast<OpenFn>(dlsym(RTLD_NEXT, "open"));
  return next(path, flags, mode);
}

int open64(const char* path, int flags, ...) {
  if (std::strcmp(path, kFakeDrmPath) == 0) return open_fake();
  va_list ap;
  va_start(ap, flags);
  const int mode = (flags & (O_CREAT | O_TMPFILE)) != 0 ? va_arg(ap, int) : 0;
  va_end(ap);
  static const auto next = reinterpret_cast<OpenFn>(dlsym(RTLD_NEXT, "open64"));
  return next(path, flags, mode);
}

int close(int fd) {
  static const auto next = reinterpret_cast<CloseFn>(dlsym(RTLD_NEXT, "close"));
  if (fd >= 0 && fd == g_dev.read_fd) {
    std::unique_lock lock(g_mutex);
    stop_vblanks(lock);
    next(g_dev.write_fd);
    g_dev.read_fd = g_dev.write_fd = -1;
    g_dev.pending.reset();
  }
  return next(fd);
}

int ioctl(int fd, unsigned long request, ...) {
  va_list ap;
  va_start(ap, request);
  void* arg = va_arg(ap, void*);
  va_end(ap);
  if (fd >= 0 && fd == g_dev.read_fd) {
    const std::lock_guard lock(g_mutex);
    return handle(request, arg);
  }
  return real_ioctl()(fd, request, arg);
}

}  // extern "C"
