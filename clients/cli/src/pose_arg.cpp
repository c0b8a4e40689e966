#include "commands.hpp"

#include <cmath>
#include <sstream>

namespace tseasl::cli {

PoseArg parsePoseArg(const std::string& text, const std::string& option) {
  std::vector<double> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t pos = 0;
      values.push_back(std::stod(item, &pos));
      if (pos != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw CLI::ValidationError(option, "expected x,y,yaw (numbers), got '" + text + "'");
    }
  }
  if (values.size() != 3 || !std::isfinite(values[0]) || !std::isfinite(values[1]) ||
      !std::isfinite(values[2])) {
    throw CLI::ValidationError(option, "expected x,y,yaw (three finite numbers), got '" + text + "'");
  }
  return {values[0], values[1], values[2]};
}

}  // namespace tseasl::cli
