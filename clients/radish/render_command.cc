// radish render MESH --out DIR: the 13 views as PNG files named by view.
// radish render MESH... --thumbnail --out DIR: one shaded thumbnail a mesh,
// DIR/<file name without extension>.png.
//
// Exit status: 0 done; 1 the extractor failed or a file could not be
// written (thumbnails: the others are still written); 2 bad usage.
#include <filesystem>
#include <fstream>
#include <string>

#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"

namespace radish::cli {
namespace {

constexpr char kRenderUsage[] =
    "usage: radish render MESH --out DIR | radish render MESH... --thumbnail "
    "--out DIR";

bool WriteBytes(const std::string& file, const std::string& bytes) {
  std::ofstream f(file, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return static_cast<bool>(f);
}

// False, having said why, when `out` cannot be made.
bool MakeFolder(const std::string& out, const CommandIo& io) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (!ec) return true;
  Fail(io, "render", "cannot create " + out + ": " + ec.message(), 1);
  return false;
}

int RenderThumbnails(ExtractorClient& client, const Args& paths,
                     const std::string& out, const CommandIo& io) {
  int code = 0;
  for (const std::string& path : paths) {
    absl::StatusOr<std::string> png = client.ThumbnailPng(path);
    if (!png.ok()) {
      code = Fail(io, "render",
                  path + ": " + std::string(png.status().message()), 1);
      continue;
    }
    const std::string file = (std::filesystem::path(out) /
                              std::filesystem::path(path).stem().concat(".png"))
                                 .string();
    if (!WriteBytes(file, *png)) {
      code = Fail(io, "render", "cannot write " + file, 1);
      continue;
    }
    io.out << file << "\n";
  }
  return code;
}

}  // namespace

int RunRender(const RenderOptions& render, const Args& paths,
              const CommandIo& io) {
  const CommonOptions& options = render.common;
  const std::string& out = options.out;
  if (paths.empty() || (paths.size() > 1 && !render.thumbnail) || out.empty()) {
    return Fail(io, "render", kRenderUsage, 2);
  }
  // No index to ask: --profile, or the default.
  absl::StatusOr<ChosenProfile> chosen =
      ChooseProfile(options.profile, nullptr);
  if (!chosen.ok())
    return Fail(io, "render", std::string(chosen.status().message()), 2);
  absl::StatusOr<v1::DescriptorParams> params =
      ParamsFrom(options.profile, *chosen);
  if (!params.ok())
    return Fail(io, "render", std::string(params.status().message()), 2);
  ExtractorClient client = MakeExtractorClient(options, *chosen);
  if (render.thumbnail) {
    if (!MakeFolder(out, io)) return 1;
    return RenderThumbnails(client, paths, out, io);
  }
  absl::StatusOr<v1::RenderViewsResponse> views =
      client.RenderFile(paths[0], *params);
  if (!views.ok()) {
    return Fail(io, "render",
                paths[0] + ": " + std::string(views.status().message()), 1);
  }
  if (!MakeFolder(out, io)) return 1;
  for (const v1::RenderedView& v : views->views()) {
    const std::string file =
        (std::filesystem::path(out) / (v.name() + ".png")).string();
    if (!WriteBytes(file, v.png())) {
      return Fail(io, "render", "cannot write " + file, 1);
    }
    io.out << file << "\n";
  }
  return 0;
}

}  // namespace radish::cli
