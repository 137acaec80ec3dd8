// `synth corpus OUTDIR [--seed N] [--signs FILE]` and `synth avatar OUT.glb [--dense-morphs]`:
// the bundled sample corpus and default avatar (deterministic).

#include <cstdio>

#include "args.h"
#include "commands.h"
#include "report.h"
#include "signcom/synth/avatar.h"
#include "signcom/synth/corpus.h"

namespace signcom::tool {
namespace {

constexpr std::string_view kUsage =
    "corpus OUTDIR [--seed N] [--signs FILE] | synth avatar OUT.glb [--dense-morphs]";

int synth_corpus(const Args& args) {
  if (args.positionals().size() != 2) return usage_error("synth", kUsage);
  synth::SynthCorpusOptions options;
  auto seed = args.integer("seed", 0, (1LL << 62));
  if (!seed) return print_error(seed.error()), 2;
  if (*seed) options.seed = static_cast<std::uint64_t>(**seed);
  if (const auto signs = args.value("signs")) options.signs_file = *signs;
  auto report = synth::write_sample_corpus(args.positionals()[1], options);
  if (!report) return print_error(report.error()), 1;
  for (const synth::SynthTakeReport& t : report->takes)
    std::printf("%-14s %6u frames, %4u glosses, %3u marker dropouts, %2u marker swaps\n", t.name.c_str(),
                t.frames, t.annotations, t.dropouts, t.swaps);
  std::printf("%zu files, %u frames, %zu glosses written to %s\n", report->files.size(), report->total_frames,
              report->gloss_instances.size(), args.positionals()[1].c_str());
  return 0;
}

int synth_avatar(const Args& args) {
  if (args.positionals().size() != 2) return usage_error("synth", kUsage);
  synth::SynthAvatarOptions options;
  options.sparse_morph_targets = !args.has("dense-morphs");
  auto report = synth::write_sample_avatar(args.positionals()[1], options);
  if (!report) return print_error(report.error()), 1;
  std::printf(
      "%s: %zu joints, %zu meshes, %zu primitives, %zu vertices, %zu triangles, %zu morph targets, "
      "%ju bytes\n",
      args.positionals()[1].c_str(), report->joints, report->meshes, report->primitives, report->vertices,
      report->triangles, report->morph_targets, report->file_bytes);
  return 0;
}

}  // namespace

int cmd_synth(const Argv& argv) {
  auto args = Args::parse(argv, {"dense-morphs"}, {"seed", "signs"});
  if (!args) return print_error(args.error()), 2;
  if (args->positionals().empty()) return usage_error("synth", kUsage);
  const std::string& what = args->positionals()[0];
  if (what == "corpus") return synth_corpus(*args);
  if (what == "avatar") return synth_avatar(*args);
  return usage_error("synth", kUsage);
}

}  // namespace signcom::tool
