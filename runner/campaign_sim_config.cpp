#include "runner/campaign_sim_config.hpp"

#include "common/toml_config.hpp"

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
  root.reject_unknown();
  return c;
}

CampaignSimConfig load_campaign_sim_config(const std::optional<std::filesystem::path>& file) {
  if (!file) return {};
  const TomlDocument doc = TomlDocument::load(*file);
  return parse_campaign_sim_config(doc.text(), file->string());
}

}  // namespace hh::runner
