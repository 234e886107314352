#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "amc/robots/robot.hpp"

namespace amc::robots {

TaskPoint parse_task_point(std::string_view text, int dim) {
  if (dim < 1 || dim > kMaxTaskDim) throw std::invalid_argument("task point: dimension must be in [1, 3]");
  TaskPoint p = TaskPoint::Zero(dim);
  if (text.empty()) return p;
  int n = 0;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item = text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    if (n == dim) {
      throw std::invalid_argument("task point '" + std::string(text) + "': more than " + std::to_string(dim) +
                                  " number(s) for this robot");
    }
    double v = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (ec != std::errc() || end != item.data() + item.size() || !std::isfinite(v)) {
      throw std::invalid_argument("task point '" + std::string(text) + "': '" + std::string(item) +
                                  "' is not a finite number");
    }
    p[n++] = v;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (n != dim) {
    throw std::invalid_argument("task point '" + std::string(text) + "': this robot's goal has " +
                                std::to_string(dim) + " coordinate(s), e.g. " + (dim == 1 ? "0.5" : dim == 2 ? "0.5,0" : "0.5,0,0"));
  }
  return p;
}

std::string to_string(const TaskPoint& p) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (i > 0) s += ", ";
    char buf[32];
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, p[i]);
    s.append(buf, ec == std::errc() ? end : buf);
  }
  return s + ")";
}

}  // namespace amc::robots
