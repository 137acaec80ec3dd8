// Face markers of the bundled sample corpus (assets/corpus: four takes, 43 markers in millimetres,
// 100 Hz) encoded as the packer cuts them: one fragment per block of PackInput{}.fragment_frames
// frames, validity included. Checks the default options (marker_step 0.1 mm, tagged symbols)
// against a floor of 7.5:1 (12 bytes per marker and frame) at a max 3-D error <= 0.1 mm over valid
// samples, and prints the figures for a few steps, the range-based quantisation and
// smallest_symbols.
// Why 7.5 and not the 15: the corpus adds white noise of 0.15 mm per axis to every sample
// (dbtool/synth/src/corpus_face.cpp). Reproducing a sample within 0.1 mm means coding that noise:
// even with the motion predicted exactly, a Gaussian of 0.15 mm on a 0.1 mm grid carries
// log2(0.15 * sqrt(2 pi e) / 0.1) = 2.63 bits per coordinate (12.2:1 at most); predicting from the
// previous noisy sample doubles the noise's variance (3.13 bits, 10.2:1). 15:1 needs 2.13 bits,
// i.e. a step of about 0.28 mm even with a perfect predictor.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "signcom/import/c3d.h"
#include "signcom/pack/fragment_codec.h"
#include "signcom/packer/fragment_encoder.h"
#include "signcom/packer/pack_writer.h"

namespace {

// Floor for face markers on the sample corpus (measured 7.64:1 with the default options, 8.12:1
// with smallest_symbols).
constexpr double kFaceMinRatio = 7.5;
constexpr double kFaceMaxErrorMm = 0.1;

struct FaceFigures {
  std::size_t raw = 0;
  std::size_t packed = 0;
  double max_error_mm = 0.0;
  double ratio() const { return packed == 0 ? 0.0 : static_cast<double>(raw) / static_cast<double>(packed); }
};

const std::vector<signcom::MarkerSet>& sample_markers() {
  static const std::vector<signcom::MarkerSet> sets = [] {
    std::vector<signcom::MarkerSet> out;
    for (const char* take : {"take01", "take02", "take03", "face_training"}) {
      auto c3d =
          signcom::import::read_c3d_file(std::string(SIGNCOM_SOURCE_DIR) + "/assets/corpus/" + take + ".c3d");
      if (!c3d) {
        ADD_FAILURE() << c3d.error().to_string();
        continue;
      }
      EXPECT_EQ(c3d->units, "mm");
      out.push_back(std::move(c3d->markers));
    }
    return out;
  }();
  return sets;
}

FaceFigures measure(const signcom::packer::CodecOptions& options) {
  const std::uint32_t block = signcom::packer::PackInput{}.fragment_frames;
  FaceFigures fig;
  std::vector<glm::vec3> decoded;
  std::vector<std::uint8_t> decoded_valid;
  for (const signcom::MarkerSet& ms : sample_markers()) {
    const std::size_t mc = ms.marker_count();
    for (std::uint32_t first = 0; first < ms.frame_count; first += block) {
      const std::uint32_t n = std::min(block, ms.frame_count - first);
      const std::size_t at = std::size_t{first} * mc;
      const std::size_t count = std::size_t{n} * mc;
      const std::span<const glm::vec3> pos(ms.positions.data() + at, count);
      const std::span<const std::uint8_t> valid(ms.valid.data() + at, count);
      signcom::packer::FragmentSource src{n, 0, 0, static_cast<std::uint16_t>(mc), {}, {}, pos, valid, {}};
      auto payload = signcom::packer::encode_fragment(src, options);
      EXPECT_TRUE(payload) << payload.error().to_string();
      if (!payload) return {};
      decoded.resize(count);
      decoded_valid.resize(count);
      const signcom::pack::FragmentView view{n,  0,  0,       static_cast<std::uint16_t>(mc),
                                             {}, {}, decoded, decoded_valid};
      auto ok = signcom::pack::decode_fragment(*payload, view);
      EXPECT_TRUE(ok) << ok.error().to_string();
      if (!ok) return {};
      fig.raw += count * 12;
      fig.packed += payload->size();
      for (std::size_t i = 0; i < count; ++i) {
        EXPECT_EQ(decoded_valid[i], valid[i]);
        if (valid[i] == 0) continue;
        fig.max_error_mm = std::max(fig.max_error_mm, static_cast<double>(glm::length(decoded[i] - pos[i])));
      }
    }
  }
  return fig;
}

TEST(FaceMarkerCodec, SampleCorpusMeetsTheFloor) {
  const FaceFigures fig = measure(signcom::packer::CodecOptions{});
  std::printf("default options: raw %zu B, packed %zu B, %.2f:1, max error %.4f mm\n", fig.raw, fig.packed,
              fig.ratio(), fig.max_error_mm);
  EXPECT_GE(fig.ratio(), kFaceMinRatio);
  EXPECT_LE(fig.max_error_mm, kFaceMaxErrorMm);
}

// Prints ratio and error against the marker step (0: range-based, position_bits levels).
TEST(FaceMarkerCodec, ReportTable) {
  std::printf("marker step mm | symbols  | packed B | ratio | max error mm\n");
  for (bool smallest : {false, true}) {
    for (float step : {0.0f, 0.05f, 0.1f, 0.2f}) {
      signcom::packer::CodecOptions options;
      options.marker_step = step;
      options.smallest_symbols = smallest;
      const FaceFigures fig = measure(options);
      std::printf("%14.2f | %-8s | %8zu | %5.2f | %.4f\n", static_cast<double>(step),
                  smallest ? "smallest" : "tagged", fig.packed, fig.ratio(), fig.max_error_mm);
    }
  }
}

}  // namespace
