// radish render MESH --out DIR: the 13 views as PNG files named by view.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "absl/flags/flag.h"
#include "clients/radish/command.h"
#include "clients/radish/common_flags.h"

namespace radish::cli {

int RunRender(const Args& paths) {
  const std::string out = absl::GetFlag(FLAGS_out);
  if (paths.size() != 1 || out.empty()) {
    return Fail("render", "usage: radish render MESH --out DIR", 2);
  }
  absl::StatusOr<v1::DescriptorParams> params = ParamsFromFlags();
  if (!params.ok())
    return Fail("render", std::string(params.status().message()), 2);
  ExtractorClient client = MakeExtractorClient();
  absl::StatusOr<v1::RenderViewsResponse> views =
      client.RenderFile(paths[0], *params);
  if (!views.ok()) {
    return Fail("render",
                paths[0] + ": " + std::string(views.status().message()), 1);
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec)
    return Fail("render", "cannot create " + out + ": " + ec.message(), 1);
  for (const v1::RenderedView& v : views->views()) {
    const std::string file =
        (std::filesystem::path(out) / (v.name() + ".png")).string();
    std::ofstream f(file, std::ios::binary);
    f.write(v.png().data(), static_cast<std::streamsize>(v.png().size()));
    if (!f) return Fail("render", "cannot write " + file, 1);
    std::printf("%s\n", file.c_str());
  }
  return 0;
}

}  // namespace radish::cli
