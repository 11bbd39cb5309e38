#include "bench_data.hpp"

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "rave/io/number_parse.hpp"
#include "rave/io/synthetic_source.hpp"
#include "rave/synthetic.hpp"

namespace rave::bench {

namespace {
std::unique_ptr<PluginRegistry> g_registry;
}

void load_registry() {
  g_registry = std::make_unique<PluginRegistry>();
  g_registry->load_path(PluginRegistry::search_path(nullptr));
}

const PluginRegistry& registry() { return *g_registry; }

const std::vector<NamedConfig>& pipelines() {
  static const std::vector<NamedConfig> list = [] {
    std::vector<NamedConfig> out;
    // The default (issue 10's tracking pipeline, <= 30 us per 300-detection 3-D scan) and the
    // paper's pipeline it replaced.
    const std::filesystem::path configs = std::filesystem::path(RAVE_SOURCE_DIR) / "configs";
    out.push_back({"default", load_config(configs / "default.toml")});
    out.push_back({"ransac_ls_filter", load_config(configs / "paper/ransac_ls_filter.toml")});
    const std::filesystem::path dir = configs / "experiments/pipelines";
    for (const char* name : {"ransac_ls", "ransac_tls", "ransac_bfgs_cauchy", "ransac_ceres_cauchy",
                             "ransac_nlopt_cauchy", "mlesac_ls", "gnc_ls", "none_bfgs_cauchy"}) {
      out.push_back({name, load_config(dir / (std::string(name) + ".toml"))});
    }
    out.push_back({"ransac_ls_fixed87", parse_config(R"(
[rejector]
plugin = "ransac"
inlier_threshold = 0.15
adaptive = false
success_probability = 0.99999
outlier_ratio = 0.5
[solver]
plugin = "ls"
)",
                                                     "ransac_ls_fixed87")});
    return out;
  }();
  return list;
}

uint32_t scans_per_sequence() {
  static const uint32_t scans = [] {
    const char* text = std::getenv("RAVE_BENCH_SCANS");
    if (text == nullptr) return kScansPerSequence;
    const std::optional<uint32_t> value = io::parse_number<uint32_t>(text);
    if (!value || *value < 1 || *value > 100000) {
      throw std::invalid_argument(std::string("RAVE_BENCH_SCANS: expected a whole number of scans "
                                              "from 1 to 100000, found '") +
                                  text + "'");
    }
    return *value;
  }();
  return scans;
}

const Sequence& sequence(const std::string& scenario, uint32_t detections) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, uint32_t>, Sequence> cache;
  const std::lock_guard lock(mutex);
  auto [it, inserted] = cache.try_emplace({scenario, detections});
  if (inserted) {
    const io::SyntheticSequence spec = io::parse_synthetic_spec(
        "synthetic:" + scenario + ":detections=" + std::to_string(detections));
    for (uint32_t k = 0; k < scans_per_sequence(); ++k) {
      double stamp = 0.0;
      // Any scenario, the hard ones (scene scenarios) too, exactly as the source delivers it.
      synthetic::LabeledScan s = io::synthetic_sequence_scan(spec, k, stamp);
      s.scan.stamp = stamp;
      it->second.scans.push_back(std::move(s.scan));
      it->second.truth.push_back(s.velocity);
    }
  }
  return it->second;
}

}  // namespace rave::bench
