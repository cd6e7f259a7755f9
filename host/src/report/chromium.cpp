#include "host/chromium.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include "core/error.hpp"

namespace thermomap::host {
namespace {

std::filesystem::path temporaryDirectory(const std::string& stem) {
  const auto base = std::filesystem::temp_directory_path();
  for (int k = 0;; ++k) {
    const auto dir = base / (stem + "-" + std::to_string(::getpid()) + "-" + std::to_string(k));
    if (std::filesystem::create_directory(dir)) return dir;
  }
}

std::string tail(const std::filesystem::path& log) {
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > 600) s = "..." + s.substr(s.size() - 600);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// Runs chromium with the arguments (its output to `log`); the exit status, or -1 past the timeout.
int runChromium(const std::filesystem::path& chromium, const std::vector<std::string>& args,
                const std::filesystem::path& log, int timeoutS) {
  std::vector<std::string> argv{chromium.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargs;
  for (std::string& a : argv) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("chromium: cannot start a process");
  if (pid == 0) {
    ::setpgid(0, 0);  // its own group: a timeout stops its helpers too
    std::FILE* out = std::fopen(log.c_str(), "w");
    if (out) {
      ::dup2(::fileno(out), 1);
      ::dup2(::fileno(out), 2);
    }
    ::execv(cargs[0], cargs.data());
    std::_Exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeoutS);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Renders the page with one output option (--print-to-pdf=F or --screenshot=F) into `out`.
void render(const std::filesystem::path& chromium, const std::filesystem::path& html, const std::filesystem::path& out,
            const std::string& option, std::vector<std::string> extra, int timeoutS, const char* what) {
  if (!std::filesystem::exists(html)) throw InputError(html.string() + ": no such page");
  const std::filesystem::path work = temporaryDirectory("thermomap-chromium");
  const std::filesystem::path result = work / out.filename(), log = work / "chromium.log";
  std::vector<std::string> args{"--headless=new", "--disable-gpu", "--no-sandbox", "--no-first-run",
                                "--no-default-browser-check", "--disable-extensions", "--allow-file-access-from-files",
                                "--user-data-dir=" + (work / "profile").string(), option + "=" + result.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  args.push_back("file://" + std::filesystem::absolute(html).string());
  const int status = runChromium(chromium, args, log, timeoutS);
  const bool made = std::filesystem::exists(result) && std::filesystem::file_size(result) > 0;
  const std::string output = tail(log);
  if (status != 0 || !made) {
    std::filesystem::remove_all(work);
    throw InputError(html.string() + ": chromium could not write the " + what +
                     (status < 0 ? " within " + std::to_string(timeoutS) + " s" : " (exit status " + std::to_string(status) + ")") +
                     (output.empty() ? "" : ": " + output));
  }
  const std::filesystem::path tmp = out.parent_path() / (out.filename().string() + ".tmp" + std::to_string(::getpid()));
  std::filesystem::copy_file(result, tmp, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::rename(tmp, out);
  std::filesystem::remove_all(work);
}

bool executable(const std::filesystem::path& p) { return ::access(p.c_str(), X_OK) == 0 && !std::filesystem::is_directory(p); }

}  // namespace

std::optional<std::filesystem::path> findChromium(const std::string& given) {
  if (!given.empty()) {
    if (!executable(given)) throw InputError("--chromium: " + given + " is not an executable");
    return std::filesystem::path(given);
  }
  if (const char* env = std::getenv("THERMOMAP_CHROMIUM"); env && *env) {
    if (!executable(env)) throw InputError("THERMOMAP_CHROMIUM: " + std::string(env) + " is not an executable");
    return std::filesystem::path(env);
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  std::vector<std::string> all;
  while (std::getline(dirs, dir, ':')) all.push_back(dir);
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
    for (const std::string& d : all)
      if (!d.empty() && executable(std::filesystem::path(d) / name)) return std::filesystem::path(d) / name;
  return std::nullopt;
}

void printToPdf(const std::filesystem::path& chromium, const std::filesystem::path& html, const std::filesystem::path& pdf,
                int timeoutS) {
  render(chromium, html, pdf, "--print-to-pdf", {"--no-pdf-header-footer"}, timeoutS, "PDF");
}

void screenshotPage(const std::filesystem::path& chromium, const std::filesystem::path& html,
                    const std::filesystem::path& png, int width, int height, int timeoutS) {
  render(chromium, html, png, "--screenshot",
         {"--window-size=" + std::to_string(width) + "," + std::to_string(height), "--hide-scrollbars"}, timeoutS,
         "screenshot");
}

}  // namespace thermomap::host
