#include "kms_output.h"

#include <cassert>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

#include <poll.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include "signcom/core/strfmt.h"
#include "signcom/platform/clock.h"

namespace signcom::platform::detail {
namespace {

static_assert(sizeof(drmModeModeInfo) == 68, "drmModeModeInfo layout");

std::unexpected<Error> ioctl_error(const char* call) {
  return fail(ErrorCode::io, "kms", strfmt("{} failed: {}", call, std::strerror(errno)));
}

// Property id named `name` on object `id` of `type`, or 0.
std::uint32_t find_property(int fd, std::uint32_t id, std::uint32_t type, const char* name,
                            std::uint64_t* value = nullptr) {
  drmModeObjectProperties* props = drmModeObjectGetProperties(fd, id, type);
  if (props == nullptr) return 0;
  std::uint32_t found = 0;
  for (std::uint32_t i = 0; i < props->count_props && found == 0; ++i) {
    drmModePropertyRes* p = drmModeGetProperty(fd, props->props[i]);
    if (p != nullptr && std::strcmp(p->name, name) == 0) {
      found = p->prop_id;
      if (value != nullptr) *value = props->prop_values[i];
    }
    drmModeFreeProperty(p);
  }
  drmModeFreeObjectProperties(props);
  return found;
}

}  // namespace

KmsOutput::~KmsOutput() {
  release();
}

KmsOutput::KmsOutput(KmsOutput&& o) noexcept {
  *this = std::move(o);
}

KmsOutput& KmsOutput::operator=(KmsOutput&& o) noexcept {
  // A flip's event carries the address of the output that queued it.
  assert(!o.pending_ && "a KmsOutput moves only with no flip in flight");
  if (this != &o) {
    release();
    fd_ = std::exchange(o.fd_, -1);
    atomic_ = o.atomic_;
    monotonic_timestamps_ = o.monotonic_timestamps_;
    pending_ = std::exchange(o.pending_, false);
    connector_id_ = o.connector_id_;
    crtc_id_ = o.crtc_id_;
    plane_id_ = o.plane_id_;
    mode_blob_ = std::exchange(o.mode_blob_, 0);
    std::memcpy(mode_info_, o.mode_info_, sizeof(mode_info_));
    mode_ = o.mode_;
    props_ = o.props_;
    stats_ = o.stats_;
    last_flip_ns_ = o.last_flip_ns_;
    frames_ = o.frames_;
    in_flight_ = o.in_flight_;
    on_screen_ = o.on_screen_;
    retired_fb_ = o.retired_fb_;
  }
  return *this;
}

void KmsOutput::release() {
  if (fd_ < 0) return;
  if (pending_) (void)wait_for_flip(200);
  if (mode_blob_ != 0) drmModeDestroyPropertyBlob(fd_, mode_blob_);
  mode_blob_ = 0;
  fd_ = -1;
}

Result<KmsOutput> KmsOutput::open(int fd, bool force_legacy) {
  KmsOutput k;
  k.fd_ = fd;
  std::uint64_t cap = 0;
  k.monotonic_timestamps_ = drmGetCap(fd, DRM_CAP_TIMESTAMP_MONOTONIC, &cap) == 0 && cap == 1;
  drmSetClientCap(fd, DRM_CLIENT_CAP_UNIVERSAL_PLANES, 1);
  k.atomic_ = !force_legacy && drmSetClientCap(fd, DRM_CLIENT_CAP_ATOMIC, 1) == 0;
  drmModeRes* res = drmModeGetResources(fd);
  if (res == nullptr) return ioctl_error("DRM_IOCTL_MODE_GETRESOURCES");
  drmModeConnector* conn = nullptr;
  for (int i = 0; i < res->count_connectors && conn == nullptr; ++i) {
    drmModeConnector* c = drmModeGetConnector(fd, res->connectors[i]);
    if (c != nullptr && c->connection == DRM_MODE_CONNECTED && c->count_modes > 0) {
      conn = c;
    } else {
      drmModeFreeConnector(c);
    }
  }
  if (conn == nullptr) {
    drmModeFreeResources(res);
    return fail(ErrorCode::not_found, "kms", "no connected connector with a mode");
  }
  k.connector_id_ = conn->connector_id;
  const drmModeModeInfo* mode = &conn->modes[0];
  for (int i = 0; i < conn->count_modes; ++i) {
    if ((conn->modes[i].type & DRM_MODE_TYPE_PREFERRED) != 0) {
      mode = &conn->modes[i];
      break;
    }
  }
  std::memcpy(k.mode_info_, mode, sizeof(k.mode_info_));
  k.mode_ =
      KmsMode{mode->hdisplay, mode->vdisplay, static_cast<int>(mode->vrefresh), std::string(mode->name)};
  // The encoder's current CRTC, else the first CRTC any of the connector's encoders can drive.
  for (int e = 0; e < conn->count_encoders && k.crtc_id_ == 0; ++e) {
    drmModeEncoder* enc = drmModeGetEncoder(fd, conn->encoders[e]);
    if (enc == nullptr) continue;
    if (enc->encoder_id == conn->encoder_id && enc->crtc_id != 0) {
      k.crtc_id_ = enc->crtc_id;
    } else {
      for (int c = 0; c < res->count_crtcs && k.crtc_id_ == 0; ++c) {
        if ((enc->possible_crtcs & (1u << c)) != 0) k.crtc_id_ = res->crtcs[c];
      }
    }
    drmModeFreeEncoder(enc);
  }
  drmModeFreeConnector(conn);
  int crtc_index = -1;
  for (int c = 0; c < res->count_crtcs; ++c)
    if (res->crtcs[c] == k.crtc_id_) crtc_index = c;
  drmModeFreeResources(res);
  if (k.crtc_id_ == 0 || crtc_index < 0) {
    k.fd_ = -1;
    return fail(ErrorCode::not_found, "kms", "no CRTC can drive the connected connector");
  }
  if (k.atomic_) {
    drmModePlaneRes* planes = drmModeGetPlaneResources(fd);
    for (std::uint32_t p = 0; planes != nullptr && p < planes->count_planes && k.plane_id_ == 0; ++p) {
      drmModePlane* plane = drmModeGetPlane(fd, planes->planes[p]);
      if (plane == nullptr) continue;
      std::uint64_t type = 0;
      if ((plane->possible_crtcs & (1u << crtc_index)) != 0 &&
          find_property(fd, plane->plane_id, DRM_MODE_OBJECT_PLANE, "type", &type) != 0 &&
          type == DRM_PLANE_TYPE_PRIMARY) {
        k.plane_id_ = plane->plane_id;
      }
      drmModeFreePlane(plane);
    }
    drmModeFreePlaneResources(planes);
    if (k.plane_id_ == 0 || !k.find_atomic_props()) k.atomic_ = false;  // fall back to legacy
  }
  return k;
}

Result<void> KmsOutput::find_atomic_props() {
  Props& p = props_;
  p.conn_crtc_id = find_property(fd_, connector_id_, DRM_MODE_OBJECT_CONNECTOR, "CRTC_ID");
  p.crtc_mode_id = find_property(fd_, crtc_id_, DRM_MODE_OBJECT_CRTC, "MODE_ID");
  p.crtc_active = find_property(fd_, crtc_id_, DRM_MODE_OBJECT_CRTC, "ACTIVE");
  p.plane_fb_id = find_property(fd_, plane_id_, DRM_MODE_OBJECT_PLANE, "FB_ID");
  p.plane_crtc_id = find_property(fd_, plane_id_, DRM_MODE_OBJECT_PLANE, "CRTC_ID");
  const char* src[4] = {"SRC_X", "SRC_Y", "SRC_W", "SRC_H"};
  const char* dst[4] = {"CRTC_X", "CRTC_Y", "CRTC_W", "CRTC_H"};
  bool ok = p.conn_crtc_id && p.crtc_mode_id && p.crtc_active && p.plane_fb_id && p.plane_crtc_id;
  for (int i = 0; i < 4; ++i) {
    p.plane_src[i] = find_property(fd_, plane_id_, DRM_MODE_OBJECT_PLANE, src[i]);
    p.plane_crtc[i] = find_property(fd_, plane_id_, DRM_MODE_OBJECT_PLANE, dst[i]);
    ok = ok && p.plane_src[i] != 0 && p.plane_crtc[i] != 0;
  }
  if (!ok)
    return fail(ErrorCode::not_found, "kms",
                "an atomic property (CRTC_ID, MODE_ID, ACTIVE, FB_ID, SRC_*, CRTC_*) is missing");
  return {};
}

Result<std::uint32_t> KmsOutput::add_framebuffer(std::uint32_t handle, int width, int height,
                                                 std::uint32_t stride, std::uint32_t fourcc) {
  const std::uint32_t handles[4] = {handle, 0, 0, 0};
  const std::uint32_t pitches[4] = {stride, 0, 0, 0};
  const std::uint32_t offsets[4] = {0, 0, 0, 0};
  std::uint32_t fb = 0;
  if (drmModeAddFB2(fd_, static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height), fourcc,
                    handles, pitches, offsets, &fb, 0) != 0) {
    return ioctl_error("DRM_IOCTL_MODE_ADDFB2");
  }
  return fb;
}

void KmsOutput::remove_framebuffer(std::uint32_t fb) {
  if (fd_ >= 0 && fb != 0) drmModeRmFB(fd_, fb);
}

Result<void> KmsOutput::atomic_commit(std::uint32_t fb, bool modeset, bool test_only, bool event) {
  drmModeAtomicReq* req = drmModeAtomicAlloc();
  if (req == nullptr) return fail(ErrorCode::io, "kms", "drmModeAtomicAlloc failed");
  const Props& p = props_;
  if (modeset) {
    if (mode_blob_ == 0 && drmModeCreatePropertyBlob(fd_, mode_info_, sizeof(mode_info_), &mode_blob_) != 0) {
      drmModeAtomicFree(req);
      return ioctl_error("DRM_IOCTL_MODE_CREATEPROPBLOB");
    }
    drmModeAtomicAddProperty(req, connector_id_, p.conn_crtc_id, crtc_id_);
    drmModeAtomicAddProperty(req, crtc_id_, p.crtc_mode_id, mode_blob_);
    drmModeAtomicAddProperty(req, crtc_id_, p.crtc_active, 1);
  }
  const std::uint64_t w = static_cast<std::uint64_t>(mode_.width);
  const std::uint64_t h = static_cast<std::uint64_t>(mode_.height);
  drmModeAtomicAddProperty(req, plane_id_, p.plane_fb_id, fb);
  drmModeAtomicAddProperty(req, plane_id_, p.plane_crtc_id, crtc_id_);
  const std::uint64_t src[4] = {0, 0, w << 16, h << 16};  // 16.16 fixed point
  const std::uint64_t dst[4] = {0, 0, w, h};
  for (int i = 0; i < 4; ++i) {
    drmModeAtomicAddProperty(req, plane_id_, p.plane_src[i], src[i]);
    drmModeAtomicAddProperty(req, plane_id_, p.plane_crtc[i], dst[i]);
  }
  std::uint32_t flags = modeset ? DRM_MODE_ATOMIC_ALLOW_MODESET : DRM_MODE_ATOMIC_NONBLOCK;
  if (test_only) flags |= DRM_MODE_ATOMIC_TEST_ONLY;
  // The kernel refuses TEST_ONLY together with PAGE_FLIP_EVENT (EINVAL): the test carries no event.
  if (event && !test_only) flags |= DRM_MODE_PAGE_FLIP_EVENT;
  const int rc = drmModeAtomicCommit(fd_, req, flags, this);
  drmModeAtomicFree(req);
  if (test_only) ++stats_.test_only_commits;
  if (rc != 0) return ioctl_error(test_only ? "DRM_IOCTL_MODE_ATOMIC (TEST_ONLY)" : "DRM_IOCTL_MODE_ATOMIC");
  return {};
}

Result<void> KmsOutput::modeset(std::uint32_t fb) {
  if (atomic_) {
    if (atomic_commit(fb, true, true, false)) return atomic_commit(fb, true, false, false);
    atomic_ = false;  // the driver refused the test: legacy from now on
  }
  std::uint32_t conn = connector_id_;
  drmModeModeInfo mode;
  std::memcpy(&mode, mode_info_, sizeof(mode));
  if (drmModeSetCrtc(fd_, crtc_id_, fb, 0, 0, &conn, 1, &mode) != 0)
    return ioctl_error("DRM_IOCTL_MODE_SETCRTC");
  return {};
}

Result<KmsPresent> KmsOutput::present(std::uint32_t fb, FlipWait wait) {
  retired_fb_ = 0;
  const std::uint64_t index = frames_;
  if (index == 0) {
    if (auto r = modeset(fb); !r) return std::unexpected(r.error());
    on_screen_ = Shown{fb, index, monotonic_ns(), 0};
  } else {
    if (auto r = queue_flip(fb); !r) return std::unexpected(r.error());  // completes the frame before
    if (wait == FlipWait::own) {
      if (auto t = wait_for_flip(); !t) return std::unexpected(t.error());
    }
  }
  ++frames_;
  // The frame on screen is the one whose flip completed last: this frame once its own flip is
  // waited for, else the one before.
  const std::uint64_t behind = index - on_screen_.index;
  assert(behind <= 1);
  KmsPresent p;
  p.timing = FrameTiming{.index = index,
                         .present_ns = on_screen_.flip_ns,
                         .frames_behind = static_cast<int>(behind),
                         .source = StampSource::page_flip};
  p.sequence = on_screen_.sequence;
  p.retired_fb = retired_fb_;
  return p;
}

Result<void> KmsOutput::queue_flip(std::uint32_t fb) {
  if (pending_) {
    ++stats_.waits_for_previous_flip;
    auto w = wait_for_flip();
    if (!w) return std::unexpected(w.error());
  }
  if (atomic_) {
    if (auto t = atomic_commit(fb, false, true, true); !t) return t;
    if (auto c = atomic_commit(fb, false, false, true); !c) return c;
  } else if (drmModePageFlip(fd_, crtc_id_, fb, DRM_MODE_PAGE_FLIP_EVENT, this) != 0) {
    return ioctl_error("DRM_IOCTL_MODE_PAGE_FLIP");
  }
  pending_ = true;
  in_flight_ = Shown{fb, frames_, 0, 0};
  ++stats_.flips_queued;
  return {};
}

void KmsOutput::on_flip(int, unsigned sequence, unsigned sec, unsigned usec, void* data) {
  auto* self = static_cast<KmsOutput*>(data);
  self->pending_ = false;
  ++self->stats_.flips_completed;
  self->last_flip_ns_ = self->monotonic_timestamps_ ? static_cast<std::int64_t>(sec) * 1000000000 +
                                                          static_cast<std::int64_t>(usec) * 1000
                                                    : monotonic_ns();
  if (self->on_screen_.fb != self->in_flight_.fb) self->retired_fb_ = self->on_screen_.fb;
  self->on_screen_ = self->in_flight_;
  self->on_screen_.flip_ns = self->last_flip_ns_;
  self->on_screen_.sequence = sequence;
}

Result<std::int64_t> KmsOutput::wait_for_flip(int timeout_ms) {
  const std::int64_t deadline = monotonic_ns() + static_cast<std::int64_t>(timeout_ms) * 1000000;
  while (pending_) {
    const std::int64_t left_ms = (deadline - monotonic_ns()) / 1000000;
    if (left_ms < 0) return fail(ErrorCode::io, "kms", strfmt("no page-flip event within {} ms", timeout_ms));
    pollfd pfd{fd_, POLLIN, 0};
    const int rc = poll(&pfd, 1, static_cast<int>(left_ms) + 1);
    if (rc < 0 && errno != EINTR) return ioctl_error("poll on the DRM fd");
    if (rc <= 0) continue;
    drmEventContext ctx{};
    ctx.version = 2;
    ctx.page_flip_handler = &KmsOutput::on_flip;
    if (drmHandleEvent(fd_, &ctx) != 0) return ioctl_error("read of DRM events");
  }
  return last_flip_ns_;
}

}  // namespace signcom::platform::detail
