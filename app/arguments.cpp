#include "arguments.h"

#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "hrisim/control/control_law.h"
#include "hrisim/hri/scenarios/scenario.h"
#include "hrisim/hri/scenarios/spelling.h"

namespace hrisim::app {

std::vector<std::string> ControlLawNames(bool with_external) {
  std::vector<std::string> names(std::begin(control::kBuiltinControlLaws),
                                 std::end(control::kBuiltinControlLaws));
  if (with_external) names.emplace_back("external");
  return names;
}

std::string JoinAlternatives(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) text += i + 1 == names.size() ? " or " : ", ";
    text += names[i];
  }
  return text;
}

sigset_t BlockStopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

bool WaitStopSignal(const sigset_t& set, double seconds) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(seconds);
  ts.tv_nsec = static_cast<long>((seconds - static_cast<double>(ts.tv_sec)) * 1e9);
  return sigtimedwait(&set, nullptr, &ts) > 0;
}

std::string DefaultOutDir(const std::string& name) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + stamp;
}

double ParseNumber(const std::string& name, const std::string& text) {
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value)) {
    throw ArgumentError(name + ": '" + text + "' is not a finite number");
  }
  return value;
}

std::vector<double> ParseNumbers(const std::string& name, const std::vector<std::string>& items,
                                 std::size_t count) {
  std::vector<double> v(count, 0.0);
  if (items.empty()) return v;
  if (items.size() != count) {
    throw ArgumentError(name + ": expected " + std::to_string(count) + " numbers, got " +
                        std::to_string(items.size()));
  }
  for (std::size_t i = 0; i < count; ++i) {
    v[i] = ParseNumber(name + "[" + std::to_string(i + 1) + "]", items[i]);
  }
  return v;
}

std::vector<double> ParseNumberList(const std::string& name, const std::string& text,
                                    std::size_t expected_count) {
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto first = item.find_first_not_of(" \t");
    const auto last = item.find_last_not_of(" \t");
    item = first == std::string::npos ? "" : item.substr(first, last - first + 1);
    const std::string where = name + "[" + std::to_string(values.size() + 1) + "]";
    if (item.empty()) throw ArgumentError(where + ": empty value (expected a number)");
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(item.c_str(), &end);
    if (end != item.c_str() + item.size() || errno == ERANGE || !std::isfinite(value)) {
      throw ArgumentError(where + ": '" + item + "' is not a finite number");
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != expected_count) {
    throw ArgumentError(name + ": expected " + std::to_string(expected_count) +
                        " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return values;
}

std::string FindScenarioFile(const std::string& name) {
  if (std::filesystem::exists(name)) return name;
  const std::string in_assets = hri::ResolveAssetPath("scenarios/" + name);
  if (std::filesystem::exists(in_assets)) return in_assets;
  if (std::filesystem::exists(in_assets + ".yaml")) return in_assets + ".yaml";
  return name;
}

std::string MissingScenarioMessage(const std::string& name) {
  std::vector<std::string> shipped;
  std::error_code ec;
  for (const auto& entry :
       std::filesystem::directory_iterator(hri::ResolveAssetPath("scenarios"), ec)) {
    if (entry.path().extension() == ".yaml") shipped.push_back(entry.path().stem().string());
  }
  std::sort(shipped.begin(), shipped.end());
  std::string list;
  for (const std::string& s : shipped) list += (list.empty() ? "" : ", ") + s;
  const std::string stem = std::filesystem::path(name).stem().string();
  return "no such file, and no shipped scenario of that name" + hri::DidYouMean(stem, shipped) +
         "; shipped: " + list;
}

}  // namespace hrisim::app
