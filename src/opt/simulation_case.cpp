#include "opt/simulation_case.hpp"

#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "base/error.hpp"
#include "io/config.hpp"
#include "io/json_io.hpp"
#include "opt/study.hpp"
#include "sim/simulate.hpp"

namespace psos::opt {

namespace {

// Settled states by the rest of their config: settle() reads neither /belt nor /pulse nor
// /output, and a study simulates each occupant in its seat many times over with other belts and
// pulses. The newest kMaxEntries are kept; a key is the config's text without those parts.
class SettleCache {
 public:
  static constexpr std::size_t kMaxEntries = 64;

  static std::string key(const nlohmann::json& config) {
    nlohmann::json rest = config;
    for (const char* part : {"belt", "pulse", "output", "name", "description"}) rest.erase(part);
    return rest.dump();
  }
  std::optional<SettledState> find(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [k, state] : entries_)
      if (k == key) return state;
    return std::nullopt;
  }
  void store(std::string key, const SettledState& state) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (entries_.size() == kMaxEntries) entries_.pop_front();
    entries_.emplace_back(std::move(key), state);
  }

 private:
  std::mutex mutex_;
  std::deque<std::pair<std::string, SettledState>> entries_;
};

SettleCache& settle_cache() {
  static SettleCache cache;
  return cache;
}

SettledState cached_settled_state(const Model& model, const nlohmann::json& config) {
  std::string key = SettleCache::key(config);
  if (auto hit = settle_cache().find(key)) return *hit;
  const SettledState s = settled_state(model);
  settle_cache().store(std::move(key), s);
  return s;
}

}  // namespace

CaseOutcome simulate_case(const nlohmann::json& config) {
  CaseOutcome out;
  const Model model = build_model(config, "case config", std::filesystem::current_path());
  try {
    const SimulationResult r = simulate(model, cached_settled_state(model, config));
    out.ok = true;
    out.metrics = r.metrics;
    out.metrics["belt_residual_max_N"] = r.diagnostics.evaluations.belt_residual_max_N;
  } catch (const SimulationError& e) {
    out.ok = false;
    out.error = e.what();
  }
  return out;
}

nlohmann::json load_resolved_config(const std::filesystem::path& file) {
  nlohmann::json resolved;
  load_model(file, {}, &resolved);
  return resolved;
}

CheckedKind check_file(const std::filesystem::path& file) {
  const nlohmann::json doc = load_json_file(file);
  if (doc.is_object() && (doc.contains("design") || doc.contains("variants") ||
                          doc.contains("load_cases") || doc.contains("objective") ||
                          doc.contains("base"))) {
    validate_spec_file(file, load_resolved_config);
    return CheckedKind::kSpec;
  }
  load_model(file);
  return CheckedKind::kConfig;
}

}  // namespace psos::opt
