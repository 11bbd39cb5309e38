#include "rave/experiment/shard.hpp"

#include <algorithm>

#include "rave/error.hpp"
#include "rave/io/number_parse.hpp"

namespace rave::experiment {

namespace {

bool parse_count(std::string_view text, std::size_t& value) {
  if (text.empty() || text.front() == '0') return false;
  const std::optional<std::size_t> number = io::parse_number<std::size_t>(text);
  if (!number || *number > 100000) return false;
  value = *number;
  return true;
}

}  // namespace

Shard parse_shard(const std::string& text, const std::string& what) {
  const std::size_t slash = text.find('/');
  Shard shard;
  if (slash == std::string::npos ||
      !parse_count(std::string_view(text).substr(0, slash), shard.index) ||
      !parse_count(std::string_view(text).substr(slash + 1), shard.count) ||
      shard.index > shard.count) {
    throw InputError(what + ": expected i/n with 1 <= i <= n (e.g. 2/4), found '" + text + "'");
  }
  return shard;
}

std::vector<Cell> cells_of_shard(const Experiment& experiment, const std::vector<Cell>& cells,
                                 Shard shard) {
  struct Named {
    std::string sequence, key;
    std::size_t position;
  };
  std::vector<Named> order;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    order.push_back(
        {experiment.sequences[cells[i].sequence].name, cell_key(experiment, cells[i]), i});
  }
  std::sort(order.begin(), order.end(), [](const Named& a, const Named& b) {
    return std::tie(a.sequence, a.key) < std::tie(b.sequence, b.key);
  });
  const std::size_t n = order.size();
  const std::size_t first = (shard.index - 1) * n / shard.count;
  const std::size_t last = shard.index * n / shard.count;
  std::vector<std::size_t> chosen;
  for (std::size_t k = first; k < last; ++k) chosen.push_back(order[k].position);
  std::sort(chosen.begin(), chosen.end());
  std::vector<Cell> out;
  for (std::size_t i : chosen) out.push_back(cells[i]);
  return out;
}

}  // namespace rave::experiment
