// `synth corpus`: reads the sign file, synthesizes every take of its [[takes]] and the
// face-training take, and writes BVH, C3D, EAF, weights CSV and corpus.toml (see corpus.h).

#include "signcom/synth/corpus.h"

#include <fstream>
#include <system_error>

#include "c3d_writer.h"
#include "corpus_take.h"
#include "corpus_text.h"
#include "eaf_writer.h"
#include "sign_lexicon.h"
#include "signcom/synth/face_rig.h"

namespace signcom::synth {
namespace {

Result<void> write_file(const std::filesystem::path& path, std::string_view bytes,
                        SynthCorpusReport& report) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return fail(ErrorCode::io, path.string(), "cannot open for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) return fail(ErrorCode::io, path.string(), "write failed");
  report.files.push_back(path);
  return {};
}

std::string manifest_text(const std::vector<SynthTakeReport>& takes) {
  std::string s =
      "# The bundled synthetic sample corpus (written by `signcom-dbtool synth corpus`; see "
      "docs/corpus.md).\n"
      "[corpus]\nname = \"signcom-sample\"\nunit = \"cm\"\nrate = 100.0\n\n";
  for (const SynthTakeReport& t : takes) {
    s += "[[take]]\nname = \"" + t.name + "\"\nbvh = \"" + t.name + ".bvh\"\nc3d = \"" + t.name +
         ".c3d\"\neaf = \"" + t.name + ".eaf\"\nface_weights = \"" + t.name + "_weights.csv\"\n\n";
  }
  s += "[[parts]]\npart = \"LowerBody\"\njoints = [\"Hips\", \"*UpLeg\", \"*Leg\", \"*Foot\", "
       "\"*ToeBase\"]\n\n"
       "[[parts]]\npart = \"Spine\"\njoints = [\"Spine*\"]\n\n"
       "[[parts]]\npart = \"Head\"\njoints = [\"Neck\", \"Head\", \"*Eye\"]\n\n"
       "[[parts]]\npart = \"RightFingers\"\njoints = [\"RightHand?*\"]\n\n"
       "[[parts]]\npart = \"RightUpper\"\njoints = [\"Right*\"]\n\n"
       "[[parts]]\npart = \"LeftFingers\"\njoints = [\"LeftHand?*\"]\n\n"
       "[[parts]]\npart = \"LeftUpper\"\njoints = [\"Left*\"]\n\n"
       "[[parts]]\npart = \"Face\"\nmarkers = [\"*\"]\n\n"
       "[face]\nreference_marker = \"UpperNose\"\n\n"
       "[[tiers.gloss]]\ntier = \"RH-gloss\"\nparts = [\"RightUpper\", \"RightFingers\"]\n\n"
       "[[tiers.gloss]]\ntier = \"LH-gloss\"\nparts = [\"LeftUpper\", \"LeftFingers\"]\n\n"
       "[[tiers.field]]\ntier = \"Phonetic\"\nfield = \"phonetic\"\n\n"
       "[[tiers.field]]\ntier = \"GramClass\"\nfield = \"grammatical\"\n\n"
       "[[tiers.field]]\ntier = \"Face\"\nfield = \"face\"\ngloss_tier = \"RH-gloss\"\n\n"
       "[[tiers.field]]\ntier = \"Gaze\"\nfield = \"gaze\"\ngloss_tier = \"RH-gloss\"\n\n"
       "[[tiers.field]]\ntier = \"Sentence\"\nfield = \"sentence\"\ngloss_tier = \"RH-gloss\"\n\n"
       "[quantisation]\nrot_bits = 15\npos_bits = 16\nfragment_frames = 128\n";
  return s;
}

Result<void> write_take(const std::filesystem::path& outdir, TakeData& take, CorpusRng& rng,
                        SynthCorpusReport& report) {
  if (take.motion.frame_count == 0 || take.motion.frame_count >= 32768)
    return fail(
        ErrorCode::bad_value, "take " + take.name,
        std::to_string(take.motion.frame_count) + " frames, expected 1 to 32767 (C3D 16-bit frame numbers)");
  add_face_markers(take, rng);
  const std::string& n = take.name;
  if (auto r = write_file(outdir / (n + ".bvh"), corpus_bvh_text(take.motion), report); !r) return r;
  const std::vector<std::byte> c3d = c3d_bytes(take.markers, take.residuals);
  if (auto r = write_file(outdir / (n + ".c3d"),
                          std::string_view(reinterpret_cast<const char*>(c3d.data()), c3d.size()), report);
      !r)
    return r;
  if (auto r = write_file(outdir / (n + ".eaf"), eaf_text(take.annotations, n + ".bvh"), report); !r)
    return r;
  if (auto r = write_file(outdir / (n + "_weights.csv"),
                          corpus_weights_csv(take.weights, take.motion.frame_count, kCorpusRate), report);
      !r)
    return r;
  SynthTakeReport tr;
  tr.name = n;
  tr.frames = take.motion.frame_count;
  tr.dropouts = take.dropouts;
  tr.swaps = take.swaps;
  for (const TakeAnnotation& a : take.annotations)
    if (a.tier == "RH-gloss") {
      ++tr.annotations;
      ++report.gloss_instances[a.value];
    }
  report.total_frames += tr.frames;
  report.takes.push_back(tr);
  return {};
}

}  // namespace

Result<SynthCorpusReport> write_sample_corpus(const std::filesystem::path& outdir,
                                              const SynthCorpusOptions& options) {
  const std::filesystem::path signs =
      options.signs_file.empty() ? std::filesystem::path("assets/synth/signs.toml") : options.signs_file;
  auto lex = load_sign_lexicon(signs);
  if (!lex) return std::unexpected(lex.error());
  std::error_code ec;
  std::filesystem::create_directories(outdir, ec);
  if (ec) return fail(ErrorCode::io, outdir.string(), "cannot create the output folder: " + ec.message());

  SynthCorpusReport report;
  CorpusRng master(options.seed ^ 0x5349474E434F4D31ull);  // "SIGNCOM1"
  for (const SignTake& st : lex->takes) {
    std::vector<StoryUtterance> utterances;
    for (std::size_t i = 0; i < st.utterances.size(); ++i) {
      auto u = parse_utterance(st.utterances[i],
                               signs.string() + " take " + st.name + " utterance " + std::to_string(i + 1));
      if (!u) return std::unexpected(u.error());
      utterances.push_back(std::move(*u));
    }
    CorpusRng rng = master.fork();
    auto take = synthesize_take(*lex, st.name, utterances, rng);
    if (!take) return std::unexpected(take.error());
    if (auto r = write_take(outdir, *take, rng, report); !r) return std::unexpected(r.error());
  }
  CorpusRng face_rng = master.fork();
  TakeData face = synthesize_face_training_take(*lex, "face_training", lex->face_training_seconds, face_rng);
  if (auto r = write_take(outdir, face, face_rng, report); !r) return std::unexpected(r.error());
  if (auto r = write_file(outdir / "corpus.toml", manifest_text(report.takes), report); !r)
    return std::unexpected(r.error());
  return report;
}

}  // namespace signcom::synth
