// masonry view DIR [--port P] [--open] | --export page.html: the browser viewer (web/, issue 17) on
// an output folder, served on 127.0.0.1 only (cpp-httplib), or one self-contained HTML file.
// Eigen (through json_reader.h) before httplib.h: glibc's <resolv.h>, which httplib includes,
// defines `_res` as a macro, and Eigen names parameters `_res`.
#include "generator/core/json_reader.h"
#include <httplib.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cli/commands.h"

extern char** environ;

namespace masonry::cli {
namespace {

namespace fs = std::filesystem;

struct ViewArgs {
  std::string dir, address = "127.0.0.1", export_file;
  int port = 8000;
  bool open = false;
};

// what the viewer reads, in the order it reads them
const char* const kViewable[] = {"report.json", "parts.json", "collapse.glb", "blocks.glb", "form.svg", "force.svg", "pattern.svg", "equilibrium.svg",
                                  "block_forces.json", "interfaces.json"};

std::string slurp(const fs::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": " + what + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path web_file(const char* env, const char* built, const std::string& what) {
  const char* e = std::getenv(env);
  const fs::path p = e && *e ? fs::path(e) : fs::path(built);
  if (!fs::is_regular_file(p))
    throw IoError(p.string() + ": the viewer's " + what + " is missing (built from web/ by `npm ci` in web/ and the CMake build; " + env + " overrides)");
  return p;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) | static_cast<unsigned char>(in[i + 2]);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += t[v >> 18], out += t[(v >> 12) & 63], out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += t[v >> 18], out += t[(v >> 12) & 63], out += t[(v >> 6) & 63], out += '=';
  }
  return out;
}

// the page with one script in place of the marker; "</script" inside a script is escaped
std::string page(const std::string& index, const std::string& script_tags) {
  const std::string marker = "<!--MASONRY_SCRIPT-->";
  const auto at = index.find(marker);
  if (at == std::string::npos) throw IoError("web/index.html: no " + marker + " marker");
  return index.substr(0, at) + script_tags + index.substr(at + marker.size());
}
std::string inline_script(std::string js) {
  for (std::size_t at = 0; (at = js.find("</script", at)) != std::string::npos; at += 2) js.replace(at, 2, "<\\/");
  return "<script>" + js + "</script>";
}

int run_view(const ViewArgs& a) {
  const fs::path dir(a.dir);
  if (!fs::is_directory(dir)) throw InvalidInput(a.dir + ": not a folder (give the --out folder of run, blocks or simulate --record)");
  std::vector<std::string> files;
  for (const char* f : kViewable)
    if (fs::is_regular_file(dir / f)) files.push_back(f);
  if (std::find(files.begin(), files.end(), "blocks.glb") == files.end() && std::find(files.begin(), files.end(), "collapse.glb") == files.end())
    throw InvalidInput(a.dir + ": nothing to view: no blocks.glb or collapse.glb (outputs of `masonry run`, `blocks`, `simulate --record`)");
  if (a.address != "127.0.0.1" && a.address != "localhost")
    throw InvalidInput("--address " + a.address + ": the viewer serves this machine only (127.0.0.1); use an SSH tunnel to look from elsewhere");
  nlohmann::json manifest;
  manifest["title"] = fs::absolute(dir).lexically_normal().filename().string();
  if (std::find(files.begin(), files.end(), "report.json") != files.end()) {
    try {
      const auto r = parse_json(slurp(dir / "report.json", "report"), (dir / "report.json").string());
      if (r.is_object() && r.contains("scene") && r["scene"].is_string()) manifest["title"] = r["scene"].get<std::string>() + " — " + manifest["title"].get<std::string>();
    } catch (const InvalidInput&) {  // the page shows what it can without the title
    }
  }
  manifest["files"] = files;
  const std::string index = slurp(web_file("MASONRY_VIEWER_HTML", MASONRY_VIEWER_HTML, "page"), "viewer page");
  const std::string bundle = slurp(web_file("MASONRY_VIEWER_JS", MASONRY_VIEWER_JS, "script"), "viewer script");

  if (!a.export_file.empty()) {
    nlohmann::json embed;
    embed["manifest"] = manifest;
    for (const auto& f : files) embed["files"][f] = base64(slurp(dir / f, f));
    const std::string html = page(index, inline_script("window.__MASONRY_EMBED = " + embed.dump() + ";") + "\n" + inline_script(bundle));
    const fs::path out(a.export_file), tmp = out.string() + ".tmp";
    {
      std::ofstream o(tmp, std::ios::binary);
      if (!(o << html) || !o.flush()) throw IoError(tmp.string() + ": cannot write");
    }
    fs::rename(tmp, out);
    std::cerr << "masonry view: wrote " << out.string() << " (" << html.size() / 1024 << " KiB, " << files.size() << " files inlined)\n";
    return kExitOk;
  }

  httplib::Server svr;
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, with which a second viewer on a port in
  // use would silently share it instead of failing
  svr.set_socket_options([](socket_t sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const std::string served = page(index, "<script src=\"viewer.js\"></script>");
  svr.Get("/", [&](const httplib::Request&, httplib::Response& res) { res.set_content(served, "text/html; charset=utf-8"); });
  svr.Get("/viewer.js", [&](const httplib::Request&, httplib::Response& res) { res.set_content(bundle, "text/javascript"); });
  svr.Get("/manifest.json", [&](const httplib::Request&, httplib::Response& res) { res.set_content(manifest.dump(), "application/json"); });
  svr.Get(R"(/files/([A-Za-z0-9_.]+))", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    if (std::find(files.begin(), files.end(), name) == files.end()) {
      res.status = 404;
      return;
    }
    std::ifstream in(dir / name, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    const bool glb = name.size() > 4 && name.substr(name.size() - 4) == ".glb";
    const bool svg = name.size() > 4 && name.substr(name.size() - 4) == ".svg";
    res.set_content(s.str(), glb ? "model/gltf-binary" : svg ? "image/svg+xml" : "application/json");
  });
  int port = a.port;
  if (port == 0) {
    port = svr.bind_to_any_port("127.0.0.1");
    if (port <= 0) throw IoError("127.0.0.1: cannot listen on any port");
  } else if (!svr.bind_to_port("127.0.0.1", port)) {
    throw IoError("127.0.0.1:" + std::to_string(port) + ": cannot listen (the port is in use, or below 1024 without privileges); try --port 0 for a free one");
  }
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";
  std::cout << "masonry view: " << url << "  (" << files.size() << " files of " << a.dir << "; Ctrl-C stops)" << std::endl;
  if (a.open) {
    std::string opener = "xdg-open";
    std::vector<char*> argv = {opener.data(), const_cast<char*>(url.c_str()), nullptr};
    pid_t pid;
    if (posix_spawnp(&pid, opener.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
      std::cerr << "masonry view: cannot start xdg-open; open " << url << " yourself\n";
  }
  svr.listen_after_bind();
  return kExitOk;
}

}  // namespace

CLI::App* add_view_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ViewArgs>();
  CLI::App* cmd = app.add_subcommand("view", "Look at an output folder in the browser: blocks, collapse, diagrams, report (web/)");
  cmd->add_option("dir", args->dir, "Output folder of run, blocks or simulate --record")->required();
  cmd->add_option("--port", args->port, "Port on 127.0.0.1 (0: any free port; default 8000)")->check(CLI::Range(0, 65535));
  cmd->add_option("--address", args->address, "Listening address: 127.0.0.1 only (anything else is refused)");
  cmd->add_flag("--open", args->open, "Open the page in the default browser (xdg-open)");
  cmd->add_option("--export", args->export_file, "Write one self-contained HTML file (viewer, GLBs and report inlined) instead of serving");
  cmd->callback([args, &exit_code] { exit_code = guarded([&] { return run_view(*args); }); });
  return cmd;
}

}  // namespace masonry::cli
