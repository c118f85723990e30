// SPDX-License-Identifier: MIT
// kde readers: CSV / UCI data sets, model files (LoadConceptLearner, through a temporary file) and
// the JSON states behind them (ConceptLearner / OnlineKde FromJson, which the file hash guards).
#include <cstdint>
#include <string>

#include "curio/core/json.h"
#include "curio/kde/concept_learner.h"
#include "curio/kde/dataset.h"
#include "curio/kde/online_kde.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace kde = curio::kde;
  const std::string_view text = curio::fuzz::AsText(data, size);
  (void)kde::ParseCsvDataset(text, "input.csv");
  kde::CsvOptions labelled;
  labelled.label_column = "class";
  (void)kde::ParseCsvDataset(text, "input.csv", labelled);

  {
    curio::fuzz::TempInputFile file(text, "kde", ".model");
    if (file.written()) {
      kde::InputScaling scaling;
      (void)kde::LoadConceptLearner(file.path(), &scaling);
    }
  }
  // A model file is `curio-kde-model <version> fnv1a64:<hash>` then JSON: fuzz the JSON directly.
  std::string_view body = text;
  if (body.starts_with("curio-kde-model")) {
    const auto eol = body.find('\n');
    body = eol == std::string_view::npos ? std::string_view{} : body.substr(eol + 1);
  }
  auto j = curio::json::Parse(body, "input.json");
  if (j.ok()) {
    const curio::Location where{"input.json", 0, 0, ""};
    (void)kde::ConceptLearner::FromJson(*j, where);
    (void)kde::OnlineKde::FromJson(*j, where);
  }
  return 0;
}
