#include "signcom/stream/streamer.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <system_error>

#include "signcom/anim/frame_interpolation_job.h"
#include "signcom/stream/interpolate.h"

namespace signcom::stream {

namespace {

constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr std::uint32_t kFilling = 0x80000000u;
constexpr std::uint8_t kBad = 1;
constexpr std::uint8_t kReported = 2;
constexpr std::size_t kSlotAlign = 64;
constexpr int kLockAttempts = 4;

// Bytes of one decoded fragment laid out in a slot: rotations, translations, markers, validity.
struct SlotLayout {
  std::size_t rotations = 0, translations = 0, markers = 0, valid = 0, total = 0;
};

SlotLayout layout_of(const pack::FragmentView& v) {
  SlotLayout l;
  const std::size_t fc = v.frame_count;
  l.rotations = 0;
  l.translations = l.rotations + fc * v.joint_count * sizeof(glm::quat);
  l.markers = l.translations + fc * v.translated_count * sizeof(glm::vec3);
  l.valid = l.markers + fc * v.marker_count * sizeof(glm::vec3);
  l.total = l.valid + fc * v.marker_count;
  return l;
}

std::size_t system_page_size() {
  const long p = ::sysconf(_SC_PAGESIZE);
  return p > 0 ? static_cast<std::size_t>(p) : std::size_t{4096};
}

std::string errno_text(int e) {
  return std::error_code(e, std::generic_category()).message();
}

}  // namespace

Result<std::unique_ptr<Streamer>> Streamer::create(const pack::PackReader& pack, StreamerConfig config) {
  std::size_t largest = 0;
  const auto frags = pack.fragments();
  // From the per-part maxima, without reading a million fragment records.
  for (const pack::FragmentView& v : pack.max_fragment_shape().part_shapes)
    largest = std::max(largest, layout_of(v).total);
  const std::size_t slot_bytes =
      std::max<std::size_t>(kSlotAlign, pack::format::align_up(largest, kSlotAlign));
  const std::size_t slots = config.pool_budget_bytes / slot_bytes;
  if (!frags.empty() && slots < kMinSlots)
    return fail(ErrorCode::bad_value, "streamer config",
                "pool budget of " + std::to_string(config.pool_budget_bytes) + " bytes holds " +
                    std::to_string(slots) + " decoded fragments of " + std::to_string(slot_bytes) +
                    " bytes; at least " + std::to_string(kMinSlots) + " are needed");
  if (config.request_capacity == 0)
    return fail(ErrorCode::bad_value, "streamer config", "request_capacity is 0, expected at least 1");
  std::unique_ptr<Streamer> s(new (std::nothrow) Streamer(pack, std::move(config)));
  if (!s) return fail(ErrorCode::io, "streamer", "out of memory");
  s->slot_bytes_ = slot_bytes;
  s->slot_count_ = frags.empty() ? 0 : slots;
  s->slots_ = std::make_unique<Slot[]>(s->slot_count_);
  s->arena_ = std::make_unique<std::byte[]>(s->slot_count_ * slot_bytes);
  s->fragment_slot_ = std::make_unique<std::atomic<std::uint32_t>[]>(frags.size());
  s->fragment_flags_ = std::make_unique<std::atomic<std::uint8_t>[]>(frags.size());
  for (std::size_t i = 0; i < frags.size(); ++i) {
    s->fragment_slot_[i].store(kNone, std::memory_order_relaxed);
    s->fragment_flags_[i].store(0, std::memory_order_relaxed);
  }
  const std::size_t page = system_page_size();
  // The largest payload, or the largest block extent read whole, in pages, plus the page it may
  // start inside.
  const auto shape = pack.max_fragment_shape();
  const std::size_t max_read = std::max(shape.payload_bytes, shape.block_bytes);
  s->read_buffer_bytes_ = static_cast<std::size_t>(pack::format::align_up(max_read, page)) + page;
  s->read_buffer_ =
      static_cast<std::byte*>(::operator new (s->read_buffer_bytes_, std::align_val_t{page}, std::nothrow));
  if (s->read_buffer_ == nullptr) return fail(ErrorCode::io, "streamer", "out of memory for the read buffer");
  const std::size_t ring = std::bit_ceil(s->config_.request_capacity);
  s->ring_ = std::make_unique<Request[]>(ring);
  s->ring_mask_ = ring - 1;
  try {
    s->thread_ = std::thread([p = s.get()] { p->run(); });
  } catch (const std::system_error& e) {
    return fail(ErrorCode::io, "streamer", std::string("cannot start the streaming thread: ") + e.what());
  }
  return s;
}

Streamer::Streamer(const pack::PackReader& pack, StreamerConfig config)
    : pack_(pack), config_(std::move(config)), mode_(config_.read_mode) {
  if (pack_.native_handle() < 0) mode_ = ReadMode::mmap;
}

Streamer::~Streamer() {
  stop_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (read_buffer_ != nullptr) ::operator delete (read_buffer_, std::align_val_t{system_page_size()});
}

std::uint32_t Streamer::frame_count(std::uint32_t sequence) const {
  const auto seqs = pack_.sequences();
  return sequence < seqs.size() ? seqs[sequence].frame_count : 0;
}

double Streamer::frame_rate(std::uint32_t sequence) const {
  const auto seqs = pack_.sequences();
  return sequence < seqs.size() ? seqs[sequence].rate : 0.0;
}

bool Streamer::is_damaged(std::uint32_t index) const {
  return index < pack_.fragments().size() &&
         (fragment_flags_[index].load(std::memory_order_acquire) & kBad) != 0;
}

// ---- frame thread -------------------------------------------------------------------------------

bool Streamer::push(const Request& r) {
  const std::uint64_t h = ring_head_.load(std::memory_order_relaxed);
  const std::uint64_t t = ring_tail_.load(std::memory_order_acquire);
  if (h - t > ring_mask_) {
    counters_.requests_dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[h & ring_mask_] = r;
  ring_head_.store(h + 1, std::memory_order_release);
  counters_.requests.fetch_add(1, std::memory_order_relaxed);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
  return true;
}

int Streamer::pin(std::uint32_t fragment) {
  const std::uint32_t s = fragment_slot_[fragment].load(std::memory_order_acquire);
  if (s == kNone) return -1;
  Slot& slot = slots_[s];
  const std::uint32_t g = slot.guard.fetch_add(1, std::memory_order_acquire);
  if ((g & kFilling) != 0 || slot.fragment.load(std::memory_order_relaxed) != fragment) {
    slot.guard.fetch_sub(1, std::memory_order_release);
    return -1;
  }
  slot.last_use.store(use_clock_.fetch_add(1, std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  slot.pin_frame.store(frame_epoch_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  return static_cast<int>(s);
}

void Streamer::unpin(int slot) {
  slots_[static_cast<std::size_t>(slot)].guard.fetch_sub(1, std::memory_order_release);
}

Streamer::SlotData Streamer::slot_data(int slot, std::uint32_t block, std::uint32_t sequence_frames,
                                       std::size_t joints, std::size_t translated,
                                       std::size_t markers) const {
  // The shape from the sequence table and the part's joint lists, not the fragment record: the frame
  // thread reads no record.
  const std::uint32_t ff = pack_.fragment_frames();
  pack::FragmentView v;
  v.frame_count = std::min(ff, sequence_frames - block * ff);
  v.joint_count = static_cast<std::uint16_t>(joints);
  v.translated_count = static_cast<std::uint16_t>(translated);
  v.marker_count = static_cast<std::uint16_t>(markers);
  const SlotLayout l = layout_of(v);
  const std::byte* base = arena_.get() + static_cast<std::size_t>(slot) * slot_bytes_;
  SlotData d;
  d.rotations = reinterpret_cast<const glm::quat*>(base + l.rotations);
  d.translations = reinterpret_cast<const glm::vec3*>(base + l.translations);
  d.markers = reinterpret_cast<const glm::vec3*>(base + l.markers);
  d.valid = reinterpret_cast<const std::uint8_t*>(base + l.valid);
  d.first_frame = block * ff;
  d.joint_count = v.joint_count;
  d.translated_count = v.translated_count;
  d.marker_count = v.marker_count;
  return d;
}

void Streamer::note_underrun(std::uint32_t fragment, std::uint32_t sequence, BodyPart part,
                             std::uint32_t frame) {
  const std::uint8_t old = fragment_flags_[fragment].fetch_or(kReported, std::memory_order_relaxed);
  if ((old & kReported) != 0) return;  // this episode was reported and its refill requested
  const auto& f = pack_.fragments()[fragment];
  push({sequence, f.first_frame, f.first_frame + f.frame_count - 1, part_bit(part)});
  counters_.underrun_events.fetch_add(1, std::memory_order_relaxed);
  if (config_.on_event)
    config_.on_event(StreamEvent{StreamEventKind::underrun, fragment, sequence, part, frame, nullptr});
}

bool Streamer::acquire_pair(std::uint32_t sequence, BodyPart part, std::uint32_t f0, std::uint32_t f1,
                            int& s0, int& s1, std::uint32_t& i0, std::uint32_t& i1, bool& damaged) {
  damaged = false;
  // The fragments from the sequence table, as PackReader::fragment_index finds them (f0 <= f1 lie
  // inside the sequence).
  const pack::SequenceInfo& q = pack_.sequences()[sequence];
  const std::uint32_t first = q.part_first[static_cast<std::size_t>(part)];
  if (first == pack::format::kNoFragment) return false;
  const std::uint32_t ff = pack_.fragment_frames();
  i0 = first + f0 / ff;
  i1 = f1 / ff == f0 / ff ? i0 : first + f1 / ff;
  if (is_damaged(i0) || is_damaged(i1)) {
    damaged = true;
    return false;
  }
  s0 = pin(i0);
  if (s0 < 0) {
    note_underrun(i0, sequence, part, f0);
    return false;
  }
  if (i1 == i0) {
    s1 = s0;
    return true;
  }
  s1 = pin(i1);
  if (s1 < 0) {
    unpin(s0);
    note_underrun(i1, sequence, part, f1);
    return false;
  }
  return true;
}

bool Streamer::sample(std::uint32_t sequence, double frame, PartMask parts, const anim::PoseView& out) {
  const auto seqs = pack_.sequences();
  if (sequence >= seqs.size() || seqs[sequence].frame_count == 0) return false;
  const pack::SequenceInfo& q = seqs[sequence];
  assert(out.rotations.size() >= pack_.skeleton().joint_count());
  assert(out.translations.size() >= pack_.skeleton().joint_count());
  const FramePair fp = frame_pair(frame, q.frame_count);
  const std::uint32_t k0 = fp.f0 / pack_.fragment_frames(), k1 = fp.f1 / pack_.fragment_frames();
  bool underrun = false, damaged_any = false;
  for (int p = 0; p < static_cast<int>(BodyPart::Face); ++p) {
    const auto part = static_cast<BodyPart>(p);
    if ((parts & q.parts & part_bit(part)) == 0) continue;
    int s0 = -1, s1 = -1;
    std::uint32_t i0 = 0, i1 = 0;
    bool damaged = false;
    if (!acquire_pair(sequence, part, fp.f0, fp.f1, s0, s1, i0, i1, damaged)) {
      (damaged ? damaged_any : underrun) = true;
      continue;
    }
    const auto joints = pack_.part_joints(part);
    const auto moved = pack_.part_translated_joints(part);
    const SlotData a = slot_data(s0, k0, q.frame_count, joints.size(), moved.size(), 0);
    const SlotData b = s1 == s0 ? a : slot_data(s1, k1, q.frame_count, joints.size(), moved.size(), 0);
    const std::size_t r0 = std::size_t{fp.f0 - a.first_frame} * a.joint_count;
    const std::size_t r1 = std::size_t{fp.f1 - b.first_frame} * b.joint_count;
    const std::size_t t0 = std::size_t{fp.f0 - a.first_frame} * a.translated_count;
    const std::size_t t1 = std::size_t{fp.f1 - b.first_frame} * b.translated_count;
    anim::FrameInterpolationJob job;
    job.rotations0 = {a.rotations + r0, a.joint_count};
    job.rotations1 = {b.rotations + r1, b.joint_count};
    job.joints = joints;
    job.translations0 = {a.translations + t0, a.translated_count};
    job.translations1 = {b.translations + t1, b.translated_count};
    job.translated_joints = moved;
    job.t = fp.t;
    job.rotations = out.rotations;
    job.translations = out.translations;
    const bool ran = job.Run();
    assert(ran);
    (void)ran;
    unpin(s0);
    if (s1 != s0) unpin(s1);
  }
  if (underrun) counters_.underruns.fetch_add(1, std::memory_order_relaxed);
  if (damaged_any) counters_.damaged_samples.fetch_add(1, std::memory_order_relaxed);
  return !underrun && !damaged_any;
}

bool Streamer::sample_markers(std::uint32_t sequence, double frame, std::span<glm::vec3> out,
                              std::span<std::uint8_t> valid) {
  const auto seqs = pack_.sequences();
  if (sequence >= seqs.size() || seqs[sequence].frame_count == 0) return false;
  const pack::SequenceInfo& q = seqs[sequence];
  const std::size_t markers = q.marker_labels.size();
  if (markers == 0 || (q.parts & part_bit(BodyPart::Face)) == 0 || out.size() != markers ||
      valid.size() != markers)
    return false;
  const FramePair fp = frame_pair(frame, q.frame_count);
  int s0 = -1, s1 = -1;
  std::uint32_t i0 = 0, i1 = 0;
  bool damaged = false;
  if (!acquire_pair(sequence, BodyPart::Face, fp.f0, fp.f1, s0, s1, i0, i1, damaged)) {
    (damaged ? counters_.damaged_samples : counters_.underruns).fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const std::uint32_t ff = pack_.fragment_frames();
  const SlotData a = slot_data(s0, fp.f0 / ff, q.frame_count, 0, 0, markers);
  const SlotData b = s1 == s0 ? a : slot_data(s1, fp.f1 / ff, q.frame_count, 0, 0, markers);
  const std::size_t m0 = std::size_t{fp.f0 - a.first_frame} * a.marker_count;
  const std::size_t m1 = std::size_t{fp.f1 - b.first_frame} * b.marker_count;
  for (std::size_t m = 0; m < markers; ++m) {
    out[m] = lerp(a.markers[m0 + m], b.markers[m1 + m], fp.t);
    valid[m] = fp.t == 0.0f ? a.valid[m0 + m] : static_cast<std::uint8_t>(a.valid[m0 + m] & b.valid[m1 + m]);
  }
  unpin(s0);
  if (s1 != s0) unpin(s1);
  return true;
}

void Streamer::prefetch(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out,
                        PartMask parts) {
  const auto seqs = pack_.sequences();
  if (sequence >= seqs.size() || seqs[sequence].frame_count == 0 || (parts & seqs[sequence].parts) == 0)
    return;
  if (all_decoded(sequence, frame_in, frame_out, parts)) {
    counters_.prefetch_hits.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  push({sequence, frame_in, frame_out, parts});
}

bool Streamer::all_decoded(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out,
                           PartMask parts) {
  // The fragments handle() would look at, in the same order; each one found is marked as used, as
  // handle() marks it.
  const pack::SequenceInfo& q = pack_.sequences()[sequence];
  const std::uint32_t ff = pack_.fragment_frames();
  if (ff == 0) return true;
  const std::uint32_t last = q.frame_count - 1;
  const std::uint32_t ka = std::min(std::min(frame_in, frame_out), last) / ff;
  const std::uint32_t kb = std::min(std::max(frame_in, frame_out), last) / ff;
  const std::size_t fragments = pack_.fragments().size();
  const std::uint64_t tick = use_clock_.fetch_add(1, std::memory_order_relaxed) + 1;
  for (std::uint32_t k = ka; k <= kb && k < q.block_count; ++k) {
    for (int p = 0; p < kBodyPartCount; ++p) {
      if ((parts & q.parts & part_bit(static_cast<BodyPart>(p))) == 0) continue;
      const std::uint32_t first = q.part_first[static_cast<std::size_t>(p)];
      if (first == pack::format::kNoFragment || first + k >= fragments) continue;
      const std::uint32_t i = first + k;
      if ((fragment_flags_[i].load(std::memory_order_relaxed) & kBad) != 0) continue;
      const std::uint32_t s = fragment_slot_[i].load(std::memory_order_acquire);
      if (s == kNone || slots_[s].fragment.load(std::memory_order_relaxed) != i) return false;
      slots_[s].last_use.store(tick, std::memory_order_relaxed);
    }
  }
  return true;
}

void Streamer::begin_frame() {
  frame_epoch_.fetch_add(1, std::memory_order_relaxed);
}

bool Streamer::wait_idle(std::chrono::milliseconds timeout) const {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (handled_.load(std::memory_order_acquire) < ring_head_.load(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

StreamStats Streamer::stats() const {
  StreamStats s;
  s.underruns = counters_.underruns.load(std::memory_order_relaxed);
  s.underrun_events = counters_.underrun_events.load(std::memory_order_relaxed);
  s.damaged_samples = counters_.damaged_samples.load(std::memory_order_relaxed);
  s.fragments_decoded = counters_.decoded.load(std::memory_order_relaxed);
  s.bytes_read = counters_.bytes_read.load(std::memory_order_relaxed);
  s.reads = counters_.reads.load(std::memory_order_relaxed);
  s.evictions = counters_.evictions.load(std::memory_order_relaxed);
  s.damaged = counters_.damaged.load(std::memory_order_relaxed);
  s.requests = counters_.requests.load(std::memory_order_relaxed);
  s.requests_dropped = counters_.requests_dropped.load(std::memory_order_relaxed);
  s.pool_full = counters_.pool_full.load(std::memory_order_relaxed);
  s.prefetch_hits = counters_.prefetch_hits.load(std::memory_order_relaxed);
  s.pool_slots = slot_count_;
  s.pool_used_slots = counters_.used_slots.load(std::memory_order_relaxed);
  s.slot_bytes = slot_bytes_;
  s.pool_bytes = slot_count_ * slot_bytes_;
  const std::size_t frags = pack_.fragments().size();
  s.table_bytes = frags * (sizeof(std::atomic<std::uint32_t>) + sizeof(std::atomic<std::uint8_t>)) +
                  slot_count_ * sizeof(Slot) + (ring_mask_ + 1) * sizeof(Request) + read_buffer_bytes_;
  return s;
}

// ---- streaming thread ---------------------------------------------------------------------------

void Streamer::run() {
  for (;;) {
    if (stop_.load(std::memory_order_acquire)) return;
    const std::uint32_t w = wake_.load(std::memory_order_acquire);
    const std::uint64_t t = ring_tail_.load(std::memory_order_relaxed);
    if (t != ring_head_.load(std::memory_order_acquire)) {
      const Request r = ring_[t & ring_mask_];
      ring_tail_.store(t + 1, std::memory_order_release);
      handle(r);
      // The fragment records read for the requests stay mapped into this process; dropping them
      // now and then keeps the resident set from growing with the table over hours of playback.
      if (++since_release_ >= kRequestsPerTableRelease) {
        since_release_ = 0;
        pack_.release_table_pages();
      }
      handled_.fetch_add(1, std::memory_order_release);
      continue;
    }
    wake_.wait(w, std::memory_order_acquire);
  }
}

void Streamer::handle(const Request& r) {
  const auto seqs = pack_.sequences();
  if (r.sequence >= seqs.size()) return;
  const pack::SequenceInfo& q = seqs[r.sequence];
  if (q.frame_count == 0 || pack_.fragment_frames() == 0) return;
  const std::uint32_t last = q.frame_count - 1;
  const std::uint32_t a = std::min(std::min(r.frame_in, r.frame_out), last);
  const std::uint32_t b = std::min(std::max(r.frame_in, r.frame_out), last);
  const std::uint32_t ka = a / pack_.fragment_frames(), kb = b / pack_.fragment_frames();
  const std::uint64_t batch_tick = use_clock_.load(std::memory_order_relaxed);

  if (mode_ == ReadMode::mmap && pack_.native_handle() >= 0) {
    // Ask the kernel for every page of the request at once, part by part (a part's blocks are
    // contiguous in a version-1 file; in version 2 the blocks of a sequence are, all parts together,
    // so the ranges overlap and the kernel merges them).
    const std::size_t page = system_page_size();
    const auto bytes = pack_.bytes();
    for (int p = 0; p < kBodyPartCount; ++p) {
      const auto part = static_cast<BodyPart>(p);
      const auto i0 = pack_.fragment_index(r.sequence, part, a);
      const auto i1 = pack_.fragment_index(r.sequence, part, b);
      if ((r.parts & part_bit(part)) == 0 || !i0 || !i1) continue;
      const auto& f0 = pack_.fragments()[*i0];
      const auto& f1 = pack_.fragments()[*i1];
      if (f0.damaged || f1.damaged) continue;  // their offsets are not to be believed, even as a hint
      const std::uint64_t begin = f0.offset / page * page;
      const std::uint64_t end =
          std::min<std::uint64_t>(pack::format::align_up(f1.offset + f1.size, page), bytes.size());
      if (end > begin) ::madvise(const_cast<std::byte*>(bytes.data() + begin), end - begin, MADV_WILLNEED);
    }
  }

  for (std::uint32_t k = ka; k <= kb; ++k) {
    std::array<std::uint32_t, kBodyPartCount> wanted{};
    std::size_t n = 0;
    for (int p = 0; p < kBodyPartCount; ++p) {
      const auto part = static_cast<BodyPart>(p);
      if ((r.parts & q.parts & part_bit(part)) == 0) continue;
      const std::uint32_t first = q.part_first[static_cast<std::size_t>(p)];
      if (first == pack::format::kNoFragment || k >= q.block_count) continue;
      const std::uint32_t i = first + k;
      if (i >= pack_.fragments().size()) continue;
      if ((fragment_flags_[i].load(std::memory_order_relaxed) & kBad) != 0) continue;
      const std::uint32_t s = fragment_slot_[i].load(std::memory_order_acquire);
      if (s != kNone && slots_[s].fragment.load(std::memory_order_relaxed) == i) {
        slots_[s].last_use.store(use_clock_.fetch_add(1, std::memory_order_relaxed) + 1,
                                 std::memory_order_relaxed);
        continue;
      }
      wanted[n++] = i;
    }
    BlockRead block;
    const std::optional<pack::BlockInfo> extent = pack_.block_extent(r.sequence, k);
    if (mode_ == ReadMode::pread && n > 1 && extent && !extent->damaged) {
      // One read for the block: from the first wanted payload's page to the last one's end, in pages.
      std::uint64_t begin = ~std::uint64_t{0}, end = 0;
      for (std::size_t w = 0; w < n; ++w) {
        const pack::FragmentInfo& f = pack_.fragments()[wanted[w]];
        if (f.damaged) continue;
        begin = std::min(begin, f.offset);
        end = std::max(end, f.offset + f.size);
      }
      const std::size_t page = system_page_size();
      const std::uint64_t file = pack_.bytes().size();
      if (begin < end && end <= file) {
        begin = begin / page * page;
        end = std::min<std::uint64_t>(pack::format::align_up(end, page), file);
        if (end - begin <= read_buffer_bytes_) {
          int err = 0;
          block.at = begin;
          block.size = read_into_buffer(begin, static_cast<std::size_t>(end - begin), err);
        }
      }
    }
    for (std::size_t w = 0; w < n; ++w)
      if (!load(wanted[w], batch_tick, block))
        return;  // the pool is full of fragments in use: the rest waits
  }
}

std::size_t Streamer::read_into_buffer(std::uint64_t offset, std::size_t want, int& err) {
  assert(want <= read_buffer_bytes_);
  std::size_t got = 0;
  err = 0;
  while (got < want) {
    const ssize_t n =
        ::pread(pack_.native_handle(), read_buffer_ + got, want - got, static_cast<off_t>(offset + got));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : 0;
      break;
    }
    got += static_cast<std::size_t>(n);
  }
  counters_.bytes_read.fetch_add(got, std::memory_order_relaxed);
  if (got > 0) counters_.reads.fetch_add(1, std::memory_order_relaxed);
  return got;
}

int Streamer::choose_victim(std::uint64_t batch_tick) const {
  const std::uint32_t epoch = frame_epoch_.load(std::memory_order_relaxed);
  int best = -1;
  std::uint64_t best_use = ~std::uint64_t{0};
  for (std::size_t s = 0; s < slot_count_; ++s) {
    const Slot& slot = slots_[s];
    if (slot.guard.load(std::memory_order_relaxed) != 0) continue;  // being read
    if (slot.fragment.load(std::memory_order_relaxed) == kNone) return static_cast<int>(s);
    const std::uint32_t pf = slot.pin_frame.load(std::memory_order_relaxed);
    if (pf != 0 && pf + 1 >= epoch) continue;  // sampled this frame or the previous one
    const std::uint64_t use = slot.last_use.load(std::memory_order_relaxed);
    if (use > batch_tick) continue;  // used or loaded while this request is handled
    if (use < best_use) {
      best_use = use;
      best = static_cast<int>(s);
    }
  }
  return best;
}

bool Streamer::load(std::uint32_t fragment, std::uint64_t batch_tick, BlockRead& block) {
  if (const pack::FragmentDamage* d = pack_.fragment_damage(fragment)) {
    // A record the reader found damaged at open: reported like a damaged payload, nothing is read.
    mark_damaged(fragment, d->error);
    return true;
  }
  int v = -1;
  for (int attempt = 0; attempt < kLockAttempts && v < 0; ++attempt) {
    const int c = choose_victim(batch_tick);
    if (c < 0) break;
    std::uint32_t expected = 0;
    if (slots_[static_cast<std::size_t>(c)].guard.compare_exchange_strong(
            expected, kFilling, std::memory_order_acquire, std::memory_order_relaxed))
      v = c;
    else
      std::this_thread::yield();  // a sample() holds it for a few microseconds
  }
  if (v < 0) {
    counters_.pool_full.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Slot& slot = slots_[static_cast<std::size_t>(v)];
  const std::uint32_t old = slot.fragment.load(std::memory_order_relaxed);
  if (old != kNone) {
    fragment_slot_[old].store(kNone, std::memory_order_relaxed);
    slot.fragment.store(kNone, std::memory_order_relaxed);
    counters_.evictions.fetch_add(1, std::memory_order_relaxed);
    counters_.used_slots.fetch_sub(1, std::memory_order_relaxed);
  }

  const pack::FragmentInfo& f = pack_.fragments()[fragment];
  pack::FragmentView view = pack_.fragment_shape(fragment);
  const SlotLayout l = layout_of(view);
  assert(l.total <= slot_bytes_);
  std::byte* base = arena_.get() + static_cast<std::size_t>(v) * slot_bytes_;
  view.rotations = {reinterpret_cast<glm::quat*>(base + l.rotations),
                    std::size_t{view.frame_count} * view.joint_count};
  view.translations = {reinterpret_cast<glm::vec3*>(base + l.translations),
                       std::size_t{view.frame_count} * view.translated_count};
  view.markers = {reinterpret_cast<glm::vec3*>(base + l.markers),
                  std::size_t{view.frame_count} * view.marker_count};
  view.marker_valid = {reinterpret_cast<std::uint8_t*>(base + l.valid),
                       std::size_t{view.frame_count} * view.marker_count};

  Result<void> ok;
  const auto file = pack_.bytes();
  if (f.offset > file.size() || file.size() - f.offset < f.size) {
    ok = fail(ErrorCode::out_of_bounds, pack_.fragment_where(fragment), "fragment lies outside the pack");
  } else if (mode_ == ReadMode::pread && block.size > 0 && f.offset >= block.at &&
             f.offset - block.at <= block.size && f.size <= block.size - (f.offset - block.at)) {
    // Read with its block.
    ok = pack_.decode_payload(fragment, {read_buffer_ + (f.offset - block.at), f.size}, view);
  } else if (mode_ == ReadMode::pread) {
    // Alone: from its page to the end of the page holding its last byte.
    block = {};  // the buffer is reused
    const std::size_t page = system_page_size();
    const std::uint64_t begin = f.offset / page * page;
    const std::uint64_t end =
        std::min<std::uint64_t>(pack::format::align_up(f.offset + f.size, page), file.size());
    const std::size_t want = std::min<std::size_t>(read_buffer_bytes_, static_cast<std::size_t>(end - begin));
    int err = 0;
    const std::size_t got = read_into_buffer(begin, want, err);
    const std::size_t lead = static_cast<std::size_t>(f.offset - begin);
    if (got < lead + f.size)
      ok = fail(ErrorCode::io, pack_.fragment_where(fragment),
                "read " + std::to_string(got > lead ? got - lead : 0) + " of " + std::to_string(f.size) +
                    " bytes" + (err != 0 ? ": " + errno_text(err) : std::string()));
    else
      ok = pack_.decode_payload(fragment, {read_buffer_ + lead, f.size}, view);
  } else {
    const std::span<const std::byte> payload = file.subspan(f.offset, f.size);
    counters_.bytes_read.fetch_add(f.size, std::memory_order_relaxed);
    ok = pack_.decode_payload(fragment, payload, view);
    if (pack_.native_handle() >= 0) {
      // Drop this process's mapping of the pages (the page cache keeps them): resident memory
      // stays the pool's, not the pack's.
      const std::size_t page = system_page_size();
      const std::uint64_t begin = f.offset / page * page;
      const std::uint64_t end =
          std::min<std::uint64_t>(pack::format::align_up(f.offset + f.size, page), file.size());
      ::madvise(const_cast<std::byte*>(file.data() + begin), end - begin, MADV_DONTNEED);
    }
  }

  if (!ok) {
    slot.guard.fetch_sub(kFilling, std::memory_order_release);
    mark_damaged(fragment, ok.error());
    return true;
  }
  slot.fragment.store(fragment, std::memory_order_relaxed);
  slot.last_use.store(use_clock_.fetch_add(1, std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  slot.pin_frame.store(0, std::memory_order_relaxed);
  slot.guard.fetch_sub(kFilling, std::memory_order_release);
  fragment_slot_[fragment].store(static_cast<std::uint32_t>(v), std::memory_order_release);
  fragment_flags_[fragment].fetch_and(static_cast<std::uint8_t>(~kReported), std::memory_order_relaxed);
  counters_.decoded.fetch_add(1, std::memory_order_relaxed);
  counters_.used_slots.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void Streamer::mark_damaged(std::uint32_t fragment, const Error& error) {
  fragment_flags_[fragment].fetch_or(kBad, std::memory_order_release);
  counters_.damaged.fetch_add(1, std::memory_order_relaxed);
  if (config_.on_event) {
    const auto& f = pack_.fragments()[fragment];
    config_.on_event(
        StreamEvent{StreamEventKind::damaged, fragment, f.sequence, f.part, f.first_frame, &error});
  }
}

}  // namespace signcom::stream
