// SPDX-License-Identifier: MIT
#include "runner/campaign_sim_config.hpp"

#include <fmt/format.h>

#include "common/errors.hpp"
#include "common/toml_config.hpp"
#include "vocabulary/sensor_kind.hpp"

namespace hh::runner {

CampaignSimConfig parse_campaign_sim_config(const std::string& text, const std::string& file) {
  CampaignSimConfig c;
  c.file = file;
  c.text = text;
  if (text.empty()) return c;
  const TomlDocument doc = TomlDocument::parse(text, file);
  const TomlSection root = doc.root();
  if (root.has("field"))
    root.fail("field",
              "a campaign's field comes from the simulated cage; [field] is for `harness sensors read --sim`");
  if (const auto cage = root.optional_section("cage")) c.cage = cage::sim::SimParameters::from_section(*cage);
  c.sensors = sensors::sim::parse_sensor_sim_config(root);
  if (const auto disturbance = root.optional_section("disturbance"))
    c.disturbances = sensors::sim::parse_disturbance_sections(*disturbance);
  root.reject_unknown();
  return c;
}

CampaignSimConfig load_campaign_sim_config(const std::optional<std::filesystem::path>& file) {
  if (!file) return {};
  const TomlDocument doc = TomlDocument::load(*file);
  CampaignSimConfig c = parse_campaign_sim_config(doc.text(), file->string());
  c.profile = "file";
  return c;
}

CampaignSimConfig load_sim_profile(std::string_view name) {
  std::string known;
  for (const auto& p : sim_profiles()) {
    if (p.name == name) {
      CampaignSimConfig c =
          parse_campaign_sim_config(std::string(p.text), fmt::format("scenarios/sim/{}.toml", name));
      c.profile = std::string(name);
      return c;
    }
    known += (known.empty() ? "" : ", ") + std::string(p.name);
  }
  throw InputError(fmt::format("--sim-profile {}: no such simulation profile (known: {}; or give --sim-config FILE)",
                               name, known));
}

CampaignSimConfig choose_campaign_sim_config(const std::optional<std::filesystem::path>& file,
                                             const std::optional<std::string>& profile) {
  if (file && profile)
    throw InputError(fmt::format("--sim-profile {} and --sim-config {}: give one of them", *profile, file->string()));
  if (file) return load_campaign_sim_config(file);
  return load_sim_profile(profile ? std::string_view(*profile) : default_sim_profile);
}

cage::sim::SimParameters load_sim_cage_parameters(const std::optional<std::filesystem::path>& file) {
  cage::sim::SimParameters p;
  if (!file) return p;
  const TomlDocument doc = TomlDocument::load(*file);
  if (const auto section = doc.root().optional_section("cage")) p = cage::sim::SimParameters::from_section(*section);
  return p;
}

cage::sim::SimParameters load_sim_cage_parameters(std::string_view profile) { return load_sim_profile(profile).cage; }

CampaignSimConfig load_bench_sim_profile(std::string_view profile) { return load_sim_profile(profile); }

CampaignSimConfig load_bench_sim_config(const std::optional<std::filesystem::path>& file) {
  CampaignSimConfig c;
  if (!file) return c;
  const TomlDocument doc = TomlDocument::load(*file);
  const TomlSection root = doc.root();
  c.file = file->string();
  c.text = doc.text();
  c.sensors = sensors::sim::parse_sensor_sim_config(root);
  for (const auto& key : root.keys())
    if (!parse_sensor_kind(key) && key != "mcp2221" && key != "field" && key != "cage")
      throw InputError(fmt::format("{}: unknown key '{}' (sections: [rm3100], [mmc5983], [mcp2221], [field])",
                                   root.where(key), key));
  return c;
}

}  // namespace hh::runner
