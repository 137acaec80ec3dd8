#pragma once
// Streaming of a pack's fragments into a fixed pool of decoded fragments (docs/streaming.md).
//
// A Streamer implements anim::MotionSource over a PackReader. One streaming thread reads the
// fragments that prefetch() (or an underrun) asks for, checks their XXH3 checksums and decodes them
// into pool slots; the frame thread samples from decoded slots only. The handoff is lock-free: each
// slot has an atomic guard (pin count and a "being filled" bit) and each fragment an atomic slot
// number, requests travel in a fixed single-producer ring. sample(), sample_markers() and prefetch()
// never block, never take a lock and never allocate; they must all be called from one thread (the
// frame thread). The pool is sized once, at create(): slot count = pool budget / largest decoded
// fragment of the pack. Slots are evicted least recently used first, and never while pinned: a
// slot is pinned while a sample() reads it and, once begin_frame() has been called, while it was
// sampled during the current or the previous frame.

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <thread>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "signcom/anim/motion_source.h"
#include "signcom/core/body_part.h"
#include "signcom/core/error.h"
#include "signcom/pack/pack_reader.h"

namespace signcom::stream {

// How the streaming thread gets a fragment's bytes.
enum class ReadMode : std::uint8_t {
  // pread of the fragment's whole pages into one page-aligned buffer of the streaming thread: the
  // mapping of the fragments section is never touched, so the pack's pages stay out of the
  // process's resident set (default; see docs/streaming.md for the measurements).
  pread,
  // The reader's mapping, with madvise(MADV_WILLNEED) on the pages of each request before they are
  // decoded and MADV_DONTNEED after. Used automatically for readers made by from_bytes (no fd).
  mmap,
};

// What the streamer reports through StreamerConfig::on_event.
enum class StreamEventKind : std::uint8_t {
  underrun,  // the frame thread sampled a fragment that is not decoded (once per episode)
  damaged,   // a fragment failed its checksum, could not be read or did not decode, or its record was
             // found damaged at open (PackReader::fragment_damage); once per fragment
};

struct StreamEvent {
  StreamEventKind kind = StreamEventKind::underrun;
  std::uint32_t fragment = 0;  // index into PackReader::fragments()
  std::uint32_t sequence = 0;
  BodyPart part = BodyPart::LowerBody;
  std::uint32_t frame = 0;       // underrun: the frame sampled; damaged: the fragment's first frame
  const Error* error = nullptr;  // damaged only: what the reader or the codec said; valid during the call
};

// Called on the frame thread (underrun) or on the streaming thread (damaged). It must return
// quickly; the frame thread's calls must not allocate if the frame loop is to stay allocation-free.
using StreamEventFn = std::function<void(const StreamEvent&)>;

struct StreamerConfig {
  // Bytes of decoded fragments the pool may hold (the slots' storage; the tables and the read
  // buffer come on top and are reported in StreamStats).
  std::size_t pool_budget_bytes = std::size_t{16} << 20;
  // Requests the ring holds (rounded up to a power of two). A full ring drops the request (counted).
  std::size_t request_capacity = 1024;
  ReadMode read_mode = ReadMode::pread;
  StreamEventFn on_event;
};

// A snapshot of the counters. All counts are since create().
struct StreamStats {
  std::uint64_t underruns = 0;          // sample()/sample_markers() calls that found a fragment not ready
  std::uint64_t underrun_events = 0;    // underrun episodes reported (one per fragment until it is decoded)
  std::uint64_t damaged_samples = 0;    // calls that returned false because a fragment is damaged
  std::uint64_t fragments_decoded = 0;  // fragments read, checked and decoded into a slot
  std::uint64_t bytes_read = 0;         // bytes pread (page-rounded) or touched through the mapping
  std::uint64_t reads = 0;              // pread calls that brought bytes (pread mode): one per block of a
                                        // version-2 pack when several of its parts are wanted
  std::uint64_t evictions = 0;          // decoded fragments dropped from a slot to make room
  std::uint64_t damaged = 0;            // fragments marked bad (never retried)
  std::uint64_t requests = 0;           // requests queued (prefetch calls and underrun refills)
  std::uint64_t requests_dropped = 0;   // requests lost because the ring was full
  std::uint64_t pool_full = 0;          // fragments not loaded because every slot was pinned or in use
  std::uint64_t prefetch_hits = 0;      // prefetch calls that found every fragment decoded: nothing queued
  std::size_t pool_slots = 0;           // slots in the pool
  std::size_t pool_used_slots = 0;      // slots that hold a decoded fragment now
  std::size_t slot_bytes = 0;           // bytes per slot (largest decoded fragment, 64-byte rounded)
  std::size_t pool_bytes = 0;           // pool_slots * slot_bytes, <= the budget
  std::size_t table_bytes = 0;          // per-fragment tables, slot headers, ring and read buffer
};

class Streamer final : public anim::MotionSource {
 public:
  // Sizes the pool and starts the streaming thread. `pack` must outlive the streamer. Errors:
  // bad_value when the budget holds fewer than kMinSlots decoded fragments; io when the thread
  // cannot be started.
  static Result<std::unique_ptr<Streamer>> create(const pack::PackReader& pack, StreamerConfig config = {});

  // The smallest pool: one fragment boundary of one part can always be sampled.
  static constexpr std::size_t kMinSlots = 2;

  Streamer(const Streamer&) = delete;
  Streamer& operator=(const Streamer&) = delete;
  // Stops and joins the streaming thread (it finishes the fragment it is decoding, if any).
  ~Streamer() override;

  std::uint32_t frame_count(std::uint32_t sequence) const override;
  double frame_rate(std::uint32_t sequence) const override;
  bool sample(std::uint32_t sequence, double frame, PartMask parts, const anim::PoseView& out) override;
  bool sample_markers(std::uint32_t sequence, double frame, std::span<glm::vec3> out,
                      std::span<std::uint8_t> valid) override;
  // Queues a request for the fragments of these frames and parts, unless every one of them is
  // decoded already (then they are only marked as used, and StreamStats::prefetch_hits counts
  // the call): a playhead that asks for the same frames every display frame costs no wake-up of the
  // streaming thread once they are in.
  void prefetch(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out,
                PartMask parts) override;

  // Marks the start of a displayed frame (frame thread): fragments sampled during this frame and
  // the previous one are pinned against eviction. Callers that never call it get plain LRU.
  void begin_frame();

  // Test and tool helper: waits until every request queued so far has been handled (or `timeout`
  // passes; returns false then). Polls; never call it from a frame loop.
  bool wait_idle(std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) const;

  StreamStats stats() const;
  const pack::PackReader& pack() const { return pack_; }
  ReadMode read_mode() const { return mode_; }
  // True once fragment `index` is known to be damaged.
  bool is_damaged(std::uint32_t index) const;

 private:
  struct Request {
    std::uint32_t sequence = 0, frame_in = 0, frame_out = 0;
    PartMask parts = 0;
  };
  // One decoded fragment. guard: pin count in the low bits, kFilling while the streaming thread
  // writes it. fragment: which fragment it holds (kNone when empty); changed only while kFilling.
  struct alignas(64) Slot {
    std::atomic<std::uint32_t> guard{0};
    std::atomic<std::uint32_t> fragment{0xFFFFFFFFu};
    std::atomic<std::uint64_t> last_use{0};
    std::atomic<std::uint32_t> pin_frame{0};
  };
  struct SlotData {
    const glm::quat* rotations = nullptr;
    const glm::vec3* translations = nullptr;
    const glm::vec3* markers = nullptr;
    const std::uint8_t* valid = nullptr;
    std::uint32_t first_frame = 0;
    std::uint16_t joint_count = 0, translated_count = 0, marker_count = 0;
  };

  Streamer(const pack::PackReader& pack, StreamerConfig config);

  // Frame thread.
  bool push(const Request& r);
  int pin(std::uint32_t fragment);
  void unpin(int slot);
  // Where the arrays of a decoded fragment lie in `slot`: block `block` of a sequence of
  // `sequence_frames` frames, with these counts per frame (a part's joints and translated joints,
  // or the face's markers).
  SlotData slot_data(int slot, std::uint32_t block, std::uint32_t sequence_frames, std::size_t joints,
                     std::size_t translated, std::size_t markers) const;
  // Pins the fragments of `part` holding frames f0 <= f1 (s0, s1: their slots; i0, i1: their
  // indices). False when either is damaged (`damaged` set), missing or not decoded (an underrun,
  // reported and refilled).
  bool acquire_pair(std::uint32_t sequence, BodyPart part, std::uint32_t f0, std::uint32_t f1, int& s0,
                    int& s1, std::uint32_t& i0, std::uint32_t& i1, bool& damaged);
  // True when every fragment a prefetch of these frames and parts would ask for is decoded (or
  // damaged); the decoded ones are marked as used.
  bool all_decoded(std::uint32_t sequence, std::uint32_t frame_in, std::uint32_t frame_out, PartMask parts);
  void note_underrun(std::uint32_t fragment, std::uint32_t sequence, BodyPart part, std::uint32_t frame);

  // Streaming thread.
  void run();
  void handle(const Request& r);
  // The bytes of one block extent read at once (pread mode, version-2 packs): [at, at + size) of
  // the file in read_buffer_; `size` 0 when nothing is held.
  struct BlockRead {
    std::uint64_t at = 0;
    std::size_t size = 0;
  };
  // Reads [offset, offset + want) into read_buffer_ (want <= read_buffer_bytes_); the bytes read.
  std::size_t read_into_buffer(std::uint64_t offset, std::size_t want, int& err);
  bool load(std::uint32_t fragment, std::uint64_t batch_tick, BlockRead& block);
  int choose_victim(std::uint64_t batch_tick) const;
  void mark_damaged(std::uint32_t fragment, const Error& error);

  const pack::PackReader& pack_;
  StreamerConfig config_;
  ReadMode mode_ = ReadMode::pread;

  std::size_t slot_count_ = 0, slot_bytes_ = 0;
  std::unique_ptr<Slot[]> slots_;
  std::unique_ptr<std::byte[]> arena_;                           // slot_count_ * slot_bytes_
  std::byte* read_buffer_ = nullptr;                             // page-aligned, read_buffer_bytes_
  static constexpr std::uint32_t kRequestsPerTableRelease = 64;  // about a second of prefetches
  std::uint32_t since_release_ = 0;                              // streaming thread
  std::size_t read_buffer_bytes_ = 0;
  std::unique_ptr<std::atomic<std::uint32_t>[]> fragment_slot_;  // per fragment: slot or kNone
  std::unique_ptr<std::atomic<std::uint8_t>[]> fragment_flags_;  // per fragment: kBad, kReported

  std::unique_ptr<Request[]> ring_;
  std::size_t ring_mask_ = 0;
  std::atomic<std::uint64_t> ring_head_{0};  // next slot the producer writes
  std::atomic<std::uint64_t> ring_tail_{0};  // next slot the consumer reads
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> handled_{0};

  std::atomic<std::uint64_t> use_clock_{0};
  std::atomic<std::uint32_t> frame_epoch_{0};

  struct Counters {
    std::atomic<std::uint64_t> underruns{0}, underrun_events{0}, damaged_samples{0}, decoded{0},
        bytes_read{0}, reads{0}, evictions{0}, damaged{0}, requests{0}, requests_dropped{0}, pool_full{0},
        prefetch_hits{0};
    std::atomic<std::size_t> used_slots{0};
  };
  Counters counters_;

  std::thread thread_;
};

}  // namespace signcom::stream
