// SPDX-License-Identifier: MIT
#include "fields.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>

namespace curio::session::internal {

std::string Element(std::string_view field, std::size_t i) { return fmt::format("{}[{}]", field, i); }

Fields::Fields(const json::Json& object, Location where, Problems* problems)
    : object_(object), where_(std::move(where)), problems_(problems) {
  if (!object_.is_object()) {
    object_ok_ = false;
    problems_->push_back(
        InvalidData(fmt::format("expected object, got {}", json::TypeName(object_)), where_));
  }
}

Location Fields::At(std::string_view key) const {
  Location loc = where_;
  loc.field = json::Field(where_.field, key);
  return loc;
}

bool Fields::Has(std::string_view key) const {
  return object_ok_ && object_.contains(std::string(key));
}

void Fields::Problem(std::string_view key, std::string message) {
  problems_->push_back(InvalidData(std::move(message), At(key)));
}

const json::Json* Fields::Get(std::string_view key, bool required) {
  if (!object_ok_) return nullptr;
  auto it = object_.find(std::string(key));
  if (it == object_.end()) {
    if (required) Problem(key, "missing required field");
    return nullptr;
  }
  return &*it;
}

double Fields::Number(std::string_view key, double fallback, bool required) {
  const json::Json* v = Get(key, required);
  if (v == nullptr) return fallback;
  if (!v->is_number()) {
    Problem(key, fmt::format("expected number, got {}", json::TypeName(*v)));
    return fallback;
  }
  const double d = v->get<double>();
  if (!std::isfinite(d)) {
    Problem(key, "expected a finite number");
    return fallback;
  }
  return d;
}

int Fields::Integer(std::string_view key, int fallback, bool required) {
  const json::Json* v = Get(key, required);
  if (v == nullptr) return fallback;
  if (!v->is_number_integer()) {
    Problem(key, fmt::format("expected integer, got {}",
                             v->is_number() ? "fraction" : json::TypeName(*v)));
    return fallback;
  }
  const auto i = v->get<std::int64_t>();
  if (i < std::numeric_limits<int>::min() || i > std::numeric_limits<int>::max()) {
    Problem(key, fmt::format("integer {} out of range", i));
    return fallback;
  }
  return static_cast<int>(i);
}

std::string Fields::String(std::string_view key, bool required) {
  const json::Json* v = Get(key, required);
  if (v == nullptr) return {};
  if (!v->is_string()) {
    Problem(key, fmt::format("expected string, got {}", json::TypeName(*v)));
    return {};
  }
  return v->get<std::string>();
}

const json::Json* Fields::Array(std::string_view key, bool required) {
  const json::Json* v = Get(key, required);
  if (v == nullptr) return nullptr;
  if (!v->is_array()) {
    Problem(key, fmt::format("expected array, got {}", json::TypeName(*v)));
    return nullptr;
  }
  return v;
}

const json::Json* Fields::Object(std::string_view key, bool required) {
  const json::Json* v = Get(key, required);
  if (v == nullptr) return nullptr;
  if (!v->is_object()) {
    Problem(key, fmt::format("expected object, got {}", json::TypeName(*v)));
    return nullptr;
  }
  return v;
}

}  // namespace curio::session::internal
