// radish: the command-line client of radish-extractor (and, later,
// radish-index). Each subcommand is a thin, blocking call.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "clients/radish/extractor_client.h"
#include "services/common/server_main.h"

ABSL_FLAG(std::string, extractor, "127.0.0.1:50051", "radish-extractor address");
ABSL_FLAG(bool, json, false, "machine-readable output: one JSON object a line");
ABSL_FLAG(std::string, out, "", "render: folder for the PNG files");
ABSL_FLAG(std::string, align, "", "descriptor alignment: none, pca or cpca "
          "(default: the server's)");
ABSL_FLAG(int, width, 0, "rendered view width W (default: the server's, 256)");
ABSL_FLAG(int, deadline_s, 60, "deadline of each call, in seconds");

namespace radish::cli {
namespace {

constexpr char kUsage[] =
    "radish: find 3D models by their shape.\n\n"
    "Commands:\n"
    "  radish describe MESH...        print each mesh's descriptor summary\n"
    "  radish render MESH --out DIR   write the 13 views as PNG files\n\n"
    "Examples:\n"
    "  radish describe chair.obj --json\n"
    "  radish render chair.obj --out views/\n";

absl::StatusOr<v1::DescriptorParams> ParamsFromFlags() {
  v1::DescriptorParams p;
  const std::string align = absl::GetFlag(FLAGS_align);
  if (align == "none") p.set_align(v1::ALIGNMENT_NONE);
  else if (align == "pca") p.set_align(v1::ALIGNMENT_PCA);
  else if (align == "cpca") p.set_align(v1::ALIGNMENT_CPCA);
  else if (!align.empty())
    return absl::InvalidArgumentError("--align must be none, pca or cpca");
  if (absl::GetFlag(FLAGS_width) < 0)
    return absl::InvalidArgumentError("--width must be positive");
  p.set_image_size(absl::GetFlag(FLAGS_width));
  return p;
}

ExtractorClient MakeExtractor() {
  return ExtractorClient(absl::GetFlag(FLAGS_extractor),
                         std::chrono::seconds(absl::GetFlag(FLAGS_deadline_s)));
}

int Describe(const std::vector<std::string>& paths) {
  if (paths.empty()) {
    std::fprintf(stderr, "radish describe: name at least one mesh file\n");
    return 2;
  }
  auto params = ParamsFromFlags();
  if (!params.ok()) {
    std::fprintf(stderr, "radish describe: %s\n", params.status().message().data());
    return 2;
  }
  ExtractorClient client = MakeExtractor();
  const bool json = absl::GetFlag(FLAGS_json);
  int failed = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<v1::Descriptor> d = client.DescribeFile(path, *params);
    if (!d.ok()) {
      ++failed;
      std::fprintf(stderr, "%s: %s\n", path.c_str(), std::string(d.status().message()).c_str());
      if (d.status().code() == absl::StatusCode::kUnavailable) return 1;
      continue;
    }
    const std::string id = std::filesystem::path(path).stem();
    if (json) {
      std::printf(
          "{\"id\": \"%s\", \"version\": \"%s\", \"triangles\": %lu, \"vertices\": %lu, "
          "\"global\": [%s], \"local\": [%s]}\n",
          id.c_str(), d->version().c_str(), d->facts().triangles(), d->facts().vertices(),
          absl::StrJoin(d->global(), ", ").c_str(), absl::StrJoin(d->local(), ", ").c_str());
    } else {
      std::printf("%-24s %s  %8lu triangles  G[0..3] %.4f %.4f %.4f  L[0..3] %.4f %.4f %.4f\n",
                  id.c_str(), d->version().c_str(), d->facts().triangles(), d->global(0),
                  d->global(1), d->global(2), d->local(0), d->local(1), d->local(2));
    }
  }
  return failed > 0 ? 1 : 0;
}

int Render(const std::vector<std::string>& paths) {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (paths.size() != 1 || out.empty()) {
    std::fprintf(stderr, "radish render: usage: radish render MESH --out DIR\n");
    return 2;
  }
  auto params = ParamsFromFlags();
  if (!params.ok()) {
    std::fprintf(stderr, "radish render: %s\n", params.status().message().data());
    return 2;
  }
  ExtractorClient client = MakeExtractor();
  auto views = client.RenderFile(paths[0], *params);
  if (!views.ok()) {
    std::fprintf(stderr, "%s: %s\n", paths[0].c_str(), std::string(views.status().message()).c_str());
    return 1;
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  for (const v1::RenderedView& v : views->views()) {
    const std::string file = (std::filesystem::path(out) / (v.name() + ".png")).string();
    std::ofstream f(file, std::ios::binary);
    f.write(v.png().data(), static_cast<std::streamsize>(v.png().size()));
    if (!f) {
      std::fprintf(stderr, "radish render: cannot write %s\n", file.c_str());
      return 1;
    }
    std::printf("%s\n", file.c_str());
  }
  return 0;
}

}  // namespace
}  // namespace radish::cli

int main(int argc, char** argv) {
  radish::SetUsage(radish::cli::kUsage);
  std::vector<char*> positional = absl::ParseCommandLine(argc, argv);
  if (positional.size() < 2) {
    std::fputs(radish::cli::kUsage, stderr);
    return 2;
  }
  const std::string command = positional[1];
  std::vector<std::string> args(positional.begin() + 2, positional.end());
  if (command == "describe") return radish::cli::Describe(args);
  if (command == "render") return radish::cli::Render(args);
  std::fprintf(stderr, "radish: unknown command '%s'\n\n%s", command.c_str(),
               radish::cli::kUsage);
  return 2;
}
