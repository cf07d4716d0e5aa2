// SPDX-License-Identifier: MIT
#include "vocabulary/model.hpp"

#include "vocabulary/word_table.hpp"

namespace hh {
namespace {
constexpr vocabulary_detail::WordTable<Model, 6> kModels{{{Model::diagonal, "diagonal"},
                                                          {Model::full, "full"},
                                                          {Model::automatic, "auto"},
                                                          {Model::known_magnitude, "known_magnitude"},
                                                          {Model::vector, "vector"},
                                                          {Model::joint, "joint"}}};
}  // namespace

const char* to_string(Model model) { return vocabulary_detail::text_of(kModels, model); }
std::optional<Model> parse_model(std::string_view text) { return vocabulary_detail::word_of(kModels, text); }

bool is_campaign_model(Model model) { return model != Model::automatic; }
bool is_ellipsoid_model(Model model) {
  return model == Model::diagonal || model == Model::full || model == Model::automatic;
}
bool has_absolute_scale(Model model) {
  return model == Model::known_magnitude || model == Model::vector || model == Model::joint;
}

}  // namespace hh
