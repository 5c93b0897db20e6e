// The viewer's static files: a request target mapped to a file inside the web root, with its
// content type; anything that could leave the root is refused.
#include <algorithm>
#include <filesystem>

#include "viewer_core.h"

namespace hrisim::net::detail {
namespace {

namespace fs = std::filesystem;

int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decodes a path; false on a malformed escape.
bool PercentDecode(std::string_view in, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return false;
    const int hi = HexValue(in[i + 1]), lo = HexValue(in[i + 2]);
    if (hi < 0 || lo < 0) return false;
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return true;
}

std::string ContentType(const fs::path& path) {
  const std::string ext = path.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

std::string_view TargetPath(std::string_view target) {
  const std::size_t q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

StaticFile ResolveStatic(const std::string& web_root, std::string_view target) {
  StaticFile result;
  std::string path;
  if (!PercentDecode(TargetPath(target), path) || path.empty() || path[0] != '/' ||
      path.find('\0') != std::string::npos || path.find('\\') != std::string::npos ||
      path.find("//") != std::string::npos) {
    result.status = 400;
    return result;
  }
  std::string rel = path.substr(1);
  for (std::size_t start = 0; start <= rel.size();) {
    const std::size_t end = std::min(rel.find('/', start), rel.size());
    const std::string_view segment = std::string_view(rel).substr(start, end - start);
    if (segment == ".." || segment == ".") {
      result.status = 400;
      return result;
    }
    start = end + 1;
  }
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  std::error_code ec;
  const fs::path root = fs::canonical(web_root, ec);
  if (ec) return result;
  const fs::path file = fs::canonical(root / rel, ec);
  if (ec) return result;
  const std::string root_text = root.string() + "/";
  if (file.string().compare(0, root_text.size(), root_text) != 0) return result;
  if (!fs::is_regular_file(file, ec)) return result;
  result.status = 200;
  result.path = file.string();
  result.content_type = ContentType(file);
  return result;
}

}  // namespace hrisim::net::detail
