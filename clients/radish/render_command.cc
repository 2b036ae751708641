// radish render MESH --out DIR: the 13 views as PNG files named by view.
//
// Exit status: 0 done; 1 the extractor failed or a file could not be
// written; 2 bad usage.
#include <filesystem>
#include <fstream>
#include <string>

#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"

namespace radish::cli {

int RunRender(const CommonOptions& options, const Args& paths,
              const CommandIo& io) {
  const std::string& out = options.out;
  if (paths.size() != 1 || out.empty()) {
    return Fail(io, "render", "usage: radish render MESH --out DIR", 2);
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
  absl::StatusOr<v1::RenderViewsResponse> views =
      client.RenderFile(paths[0], *params);
  if (!views.ok()) {
    return Fail(io, "render",
                paths[0] + ": " + std::string(views.status().message()), 1);
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec)
    return Fail(io, "render", "cannot create " + out + ": " + ec.message(), 1);
  for (const v1::RenderedView& v : views->views()) {
    const std::string file =
        (std::filesystem::path(out) / (v.name() + ".png")).string();
    std::ofstream f(file, std::ios::binary);
    f.write(v.png().data(), static_cast<std::streamsize>(v.png().size()));
    if (!f) return Fail(io, "render", "cannot write " + file, 1);
    io.out << file << "\n";
  }
  return 0;
}

}  // namespace radish::cli
