#pragma once
// Headless Chromium (Debian `chromium`) for the pages thermomap writes: a PDF of a page, or a
// screenshot of it. Runs as `--headless=new --disable-gpu --no-sandbox` with a temporary profile,
// files only (no network is needed: the pages reference files beside them).
#include <filesystem>
#include <optional>
#include <string>

namespace thermomap::host {

// `given` where not empty (it must exist), else $THERMOMAP_CHROMIUM, else chromium,
// chromium-browser or google-chrome on PATH; nullopt when none is found.
std::optional<std::filesystem::path> findChromium(const std::string& given = {});
// What to tell a user without one.
inline constexpr const char* kChromiumHint = "install Debian's chromium (apt-get install chromium) or give --chromium PATH";

// Both write atomically (a temporary file renamed) and throw InputError naming the page with the
// tail of Chromium's output when it fails or runs past timeoutS.
void printToPdf(const std::filesystem::path& chromium, const std::filesystem::path& html, const std::filesystem::path& pdf,
                int timeoutS = 180);
void screenshotPage(const std::filesystem::path& chromium, const std::filesystem::path& html,
                    const std::filesystem::path& png, int width, int height, int timeoutS = 180);

}  // namespace thermomap::host
