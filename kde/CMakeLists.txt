# SPDX-License-Identifier: MIT
add_library(curio_kde
  src/gaussian_mixture.cc
  src/online_kde.cc
  src/compression.cc
  src/unlearning.cc
  src/concept_learner.cc
  src/util.cc
  src/dataset.cc
  src/evaluation.cc)
add_library(curio::kde ALIAS curio_kde)
target_include_directories(curio_kde PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# zlib reads gzip-compressed data sets (scikit-learn's digits.csv.gz); zlib1g-dev is in
# scripts/install-deps.
find_package(ZLIB REQUIRED)
target_link_libraries(curio_kde PUBLIC curio::core Eigen3::Eigen
  PRIVATE curio::warnings fmt::fmt ZLIB::ZLIB)
