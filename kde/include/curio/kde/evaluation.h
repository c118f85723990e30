// SPDX-License-Identifier: MIT
#pragma once
// Baselines and the evaluation protocol of ../shared/fixtures/uci/README.md: batch KDE with a
// cross-validated isotropic bandwidth, Gaussian naive Bayes, the nearest-neighbour colour method of
// ../shared/seeds/001 §3.3 (eq. 3.1), and the streaming run of a ConceptLearner (one sample at a
// time in a seeded order, then the held-out half).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "curio/core/result.h"
#include "curio/kde/concept_learner.h"
#include "curio/kde/dataset.h"

namespace curio::kde {

/// Batch Gaussian KDE with isotropic bandwidth h chosen by k-fold cross-validated log-likelihood
/// on a log grid (sklearn GridSearchCV(KernelDensity) analogue).
class BatchKde {
 public:
  /// Precondition: points non-empty, equal dimension. grid empty = 30 log-spaced values in
  /// [0.03, 5]. With fewer than `folds` points, leave-one-out.
  static BatchKde Fit(const std::vector<Eigen::VectorXd>& points, std::vector<double> grid = {},
                      int folds = 5, std::uint64_t seed = 0);
  static BatchKde WithBandwidth(const std::vector<Eigen::VectorXd>& points, double h);
  double LogDensity(const Eigen::VectorXd& x) const;
  double bandwidth() const { return h_; }

 private:
  std::vector<Eigen::VectorXd> points_;
  double h_ = 1.0;
};

/// Classifier accuracy of batch baselines on a split (features already standardised).
double BatchKdeAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                        const Split& split, int num_classes, std::uint64_t seed);
double GaussianNbAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                          const Split& split, int num_classes);
/// k-nearest-neighbour vote (Euclidean; of tied classes the one that reached the count first in
/// order of distance wins).
double NearestNeighbourAccuracy(const std::vector<Eigen::VectorXd>& x, const std::vector<int>& y,
                                const Split& split, int num_classes, int k);

/// Nearest-neighbour colour classification (seed 001 §3.3, eq. 3.1): the prototype with the least
/// squared sum of RGB differences (equivalently the least mean, the sum divided by 3).
struct ColourPrototype {
  std::string name;
  Eigen::Vector3d rgb;
};
struct NearestColourResult {
  int index = -1;
  std::vector<double> squared_sums;  // per prototype
};
NearestColourResult NearestColour(const Eigen::Vector3d& pixel,
                                  const std::vector<ColourPrototype>& prototypes);

struct StreamOptions {
  std::uint64_t seed = 0;   // split and streaming order
  double test_fraction = 0.5;
  bool standardize = true;  // z-score with the training half's statistics
  int max_per_class = 0;    // > 0: only the first n training samples of each class (few-shot)
  // > 0: project the (z-scored) features onto the first pca_dims principal components of the
  // training half (a batch preprocessing step, for high-dimensional data such as digits, d = 64).
  int pca_dims = 0;
};

/// The features RunStream learns from, for every row of `data`: z-scored with the training rows'
/// statistics (when options.standardize) and projected by their PCA (when options.pca_dims > 0).
/// `scaling` receives the standardisation (empty when off).
std::vector<Eigen::VectorXd> PrepareFeatures(const Dataset& data, const Split& split,
                                             const StreamOptions& options,
                                             InputScaling* scaling = nullptr);

/// Checkpoints of a stream (`curio kde fit --resume`): `save` is called after every `every`
/// learned samples with the number learned so far; `resume` (non-null) continues with that learner
/// after `position` samples of the seeded order. The final learner and predictions equal those of
/// an uninterrupted run; update timings cover only the samples learned in this run.
struct StreamCheckpoint {
  int every = 0;  // 0 = no checkpoints
  std::function<Status(int position, const ConceptLearner& learner)> save;
  const ConceptLearner* resume = nullptr;
  int position = 0;
};

struct StreamResult {
  double accuracy = 0.0;               // argmax over the known values (unknown ignored)
  double accuracy_with_unknown = 0.0;  // "unknown" counted as an error
  double unknown_rate = 0.0;           // fraction of test points where "unknown" wins
  int train_size = 0, test_size = 0;
  std::vector<int> components;          // per value, after training
  std::vector<double> update_us;        // thread CPU time of every Learn call, microseconds
  std::vector<double> update_wall_us;   // wall-clock time of every Learn call
  double median_update_wall_us = 0.0;
  double median_update_us = 0.0, mean_update_us = 0.0, max_update_us = 0.0;
  std::vector<int> predictions;         // per test row, -1 = unknown
  InputScaling scaling;                 // the standardisation applied (empty when off)
};

/// Streams the training part into a fresh ConceptLearner (values named as they arrive), then
/// classifies the test part. InvalidArgument for bad options.
Result<StreamResult> RunStream(const ConceptLearnerOptions& learner_options, const Dataset& data,
                               const StreamOptions& options, ConceptLearner* trained = nullptr,
                               const StreamCheckpoint* checkpoint = nullptr);

double Median(std::vector<double> v);

}  // namespace curio::kde
