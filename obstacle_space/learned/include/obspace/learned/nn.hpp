#pragma once
/// \file
/// The learned generator (paper Sec. "Neural networks architecture"): a LibTorch transformer that
/// maps ~100 normalised samples and alpha to an obstacle space, either the paper's way (min-max
/// input, 4 vertices, multi-label loss) or the family models' (whitened input, a support function
/// in K directions, a coverage loss); its training data, training, and model files
/// (docs/learning.md).
/// LibTorch stays out of this header.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <obspace/obstacle_space/cluster.hpp>
#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/generator.hpp>

namespace obspace {

/// Network sizes (defaults sized for a 2-core machine; the paper's is d_model 864, 6 heads,
/// 6 layers; docs/learning.md).
struct NnConfig {
  int d_model = 64;
  int heads = 4;
  int layers = 2;
  int feedforward = 128;
  int head_hidden = 128;  ///< width of the 2-layer head on the alpha token
  double dropout = 0.0;
  /// Input normalisation: "minmax" (the paper's x' = (x - min) / (max - min), per set or fixed)
  /// or "whiten" (each set by its mean and principal axes, scaled to unit variance, axis signs
  /// fixed by the third moment; the anisotropy and the sample count become inputs). The network
  /// predicts in these coordinates and the output is mapped back (docs/learning.md).
  std::string input = "minmax";
  /// Output: "quad" (4 vertices, the paper's) or "support" (a centre and the support distances
  /// in `directions` evenly spaced directions: an intersection of half-planes, convex by
  /// construction).
  std::string output = "quad";
  int directions = 16;  ///< support output: K, in [3, 64]
};

/// 8 numbers: 4 vertices (x0, y0, ..., x3, y3), counter-clockwise from the canonical first vertex.
using Quad = std::array<double, 8>;

/// The canonical vertex order of a quadrilateral: counter-clockwise, starting at the vertex with
/// the smallest x + y (ties: smallest x). Labels and outputs use it so the loss compares like
/// with like.
Quad canonicalQuad(const ConvexPolygon& polygon);

/// One obstacle of a training set: a pool of its samples (visible sets are drawn from it), its
/// truth samples (to measure coverage), and per alpha its expert labels in canonical order [m].
struct DatasetInstance {
  PointMatrix pool = PointMatrix(0, 2);
  PointMatrix truth = PointMatrix(0, 2);
  std::vector<std::vector<Quad>> labels;  ///< [alpha index][label]
  std::string description;                ///< the instance's parameters (JSON)
};

/// A multi-label training set (file format: docs/learning.md).
struct Dataset {
  std::string family;
  std::string protocol;  ///< "paper" or "family"
  std::uint64_t seed = 0;
  std::uint64_t instance_seed = 0;  ///< paper protocol: the one instance (0: not recorded)
  std::vector<double> alphas;
  std::vector<DatasetInstance> train;
  std::vector<DatasetInstance> validation;
  std::string command;     ///< how it was made
  std::string provenance;  ///< JSON object: what made it (version, revision, command, seeds)
};

/// Writes a dataset: magic, version, header, payload and an FNV-1a 64 checksum.
void saveDataset(const std::filesystem::path& path, const Dataset& dataset);
/// Reads a dataset; throws InvalidInput for a missing, truncated, corrupt or foreign file.
Dataset loadDataset(const std::filesystem::path& path);

/// Settings of one training run.
struct TrainConfig {
  NnConfig net{};
  int steps = 4000;   ///< optimiser steps (0: the untrained network, calibrated)
  int batch = 64;     ///< examples per step
  int visible = 100;  ///< samples per input set
  /// Sample counts trained on: each step draws one count in [visible_min, visible_max] (0: both
  /// equal visible). A whitened model refuses other counts; docs/learning.md says why.
  int visible_min = 0;
  int visible_max = 0;
  /// "mse" (the paper's multi-label loss on expert labels; quad output), "coverage" (the certified
  /// area surrogate: log area + 2 (mean + tail_z sd) of the log needed scale over the batch,
  /// measured on held-out pool samples; support output) or "auto" (mse for quad, coverage for
  /// support).
  std::string loss = "auto";
  double coverage_tail_z = 2.33;  ///< coverage loss: the quantile of the needed scale aimed at
  int coverage_truth = 1000;      ///< coverage loss: pool samples (not visible) per example
  int targets = 10;               ///< expert labels per example (paper: 10); the loss takes the min
  double learning_rate = 1e-3;
  double final_learning_rate = 5e-5;  ///< cosine decay from learning_rate to this
  int threads = 2;  ///< LibTorch intra-op threads the caller set (recorded in the manifest)
  std::uint64_t seed = 1;
  /// Min-max normalisation of the input: "set" (each visible set by its own min and max),
  /// "fixed" (one min and max of the training data, for a model of one known obstacle), or
  /// "auto" (fixed for paper-protocol data, set otherwise). docs/learning.md says why.
  std::string normalization = "auto";
  int validate_every = 500;                ///< steps between validation reports (0: never)
  int validation_tasks = 200;              ///< tasks per alpha for reports and calibration
  double calibration_correctness = 0.99;   ///< calibrate each alpha to this share above alpha
  double calibration_margin_sigmas = 3.0;  ///< ... above alpha + this many binomial sd of the
                                           ///< validation truth's coverage estimate
  std::filesystem::path checkpoint;        ///< written every validate_every steps if not empty
  std::filesystem::path resume;            ///< continue from this checkpoint if not empty
  /// Data-parallel training (docs/scale.md): with several processes each one computes the
  /// gradient of its contiguous share of every batch and the gradients are summed over the
  /// processes (Cluster::allreduceSum) before the step, so every process keeps the same model;
  /// only process 0 writes checkpoints. Null: this process alone (the batch is not split).
  std::shared_ptr<const Cluster> cluster;
};

/// One progress record of training.
struct TrainProgress {
  int step = 0;
  double loss = 0.0;              ///< mean training loss since the last record
  double validation_mae_pp = -1;  ///< on held-out tasks, uncalibrated; -1 when not measured
  double validation_correctness = -1;
  double elapsed_s = 0.0;
};

/// How much of their own input a model's spaces hold on the obstacles it was made for: per alpha,
/// the 0.1% quantile of in-sample coverage (the share of the visible samples inside the
/// calibrated space) over `tasks` tasks of its family and protocol, at sample counts spread over
/// the accepted range (docs/learning.md, "Fit check"). nn refuses a space whose in-sample coverage
/// falls below fitThreshold(alpha): this quantile less kFitMargin.
struct FitRecord {
  std::vector<double> alphas;         ///< increasing, in (0, 1)
  std::vector<double> coverage_q001;  ///< per alpha
  int tasks = 0;                      ///< per alpha
  std::string measured_by;            ///< the command (or recipe) that measured it
  bool empty() const { return alphas.empty(); }
};

/// How far below the recorded 0.1% quantile an in-sample coverage must fall to be refused.
inline constexpr double kFitMargin = 0.15;

class NnModel;
using NnModelPtr = std::shared_ptr<const NnModel>;

/// Recalibrates a trained model on the dataset's validation tasks (the rule trainModel ends with,
/// with config's validation and calibration settings); returns the new scales.
std::vector<double> calibrateModel(NnModel& model, const Dataset& data, const TrainConfig& config);

/// LibTorch's process-wide settings, which belong to the program (docs/architecture.md, "What the
/// app owns"): glibc's allocator tuned for LibTorch's buffers, LibTorch's intra-op thread count
/// (an OpenMP setting of each thread) and LibTorch's global generator. obspace's libraries never
/// build one; a program builds one at start and hands it to what needs it (trainModel, and
/// workerStart into Runtime::worker_start). The only code of the libraries that touches
/// process state is this class's (torch_process.cpp).
class TorchProcess {
 public:
  /// Tunes glibc's malloc once per process (M_MMAP_MAX 0, M_TRIM_THRESHOLD 512 MiB: 6x faster
  /// batched inference, 2.6x faster training, docs/performance.md) and sets the calling thread's
  /// LibTorch thread count to max(1, threads).
  explicit TorchProcess(int threads);
  int threads() const { return threads_; }
  /// Sets the calling thread's LibTorch thread count to threads().
  void applyToThisThread() const;
  /// A worker-thread start (Runtime::worker_start) that sets each worker's LibTorch thread count
  /// to max(1, threads) (nothing else): with it, nn's results do not depend on which worker
  /// thread runs a job.
  static std::function<void()> workerStart(int threads);
  /// Seeds LibTorch's global generator (weight initialisation and dropout in training).
  void seed(std::uint64_t seed) const;

 private:
  int threads_;
};

/// Trains a model on the dataset; calls progress after every validation (and at the end), and
/// returns the trained, calibrated model. Seeds LibTorch's global generator with config.seed
/// through the program's TorchProcess (whose thread count it trains with); deterministic for a
/// seed with one LibTorch thread.
std::shared_ptr<NnModel> trainModel(const Dataset& data, const TrainConfig& config,
                                    const TorchProcess& torch,
                                    const std::function<void(const TrainProgress&)>& progress = {});

/// A trained network with its calibration and manifest.
///
/// const methods are thread-safe (inference is serialised inside).
class NnModel {
 public:
  ~NnModel();
  /// Loads a model file; throws InvalidInput for a missing, truncated, corrupt or foreign file.
  static std::shared_ptr<NnModel> load(const std::filesystem::path& path);
  /// Writes the model file (magic, version, header, LibTorch payload, checksum).
  void save(const std::filesystem::path& path) const;

  /// The family and protocol the model was trained for.
  const std::string& family() const;
  /// The sample counts the model accepts: [min, max] (0, 0: any). generate() refuses others.
  std::pair<int, int> acceptedCounts() const;
  const std::string& protocol() const;
  /// The manifest (JSON object): sizes, data, training, calibration; extended by the caller.
  std::string manifest() const;
  void setManifest(std::string json);
  /// FNV-1a 64 of the model file's bytes (of the bytes save() would write, for a model that was
  /// never loaded): what a certificate and every output record as the model's identity.
  std::uint64_t checksum() const;
  /// The file name the model was loaded from ("" for a model made in memory).
  const std::string& fileName() const;
  /// The fit record (empty if never measured: obspace qualify).
  const FitRecord& fit() const;
  /// Replaces the fit record (alphas increasing in (0, 1), one quantile in [0, 1] each).
  void setFit(FitRecord fit);
  /// The least in-sample coverage nn accepts at alpha: the recorded quantile, interpolated
  /// linearly between recorded alphas and held above the last, less kFitMargin; -infinity below
  /// the first recorded alpha or without a record (nothing to compare with).
  double fitThreshold(double alpha) const;
  /// Calibration scale per trained alpha (1 = uncalibrated).
  const std::vector<double>& alphas() const;
  const std::vector<double>& scales() const;
  /// Replaces the calibration scales (one per trained alpha, each > 0).
  void setCalibration(std::vector<double> scales);

  /// Obstacle spaces for many sample sets at once (one batched forward pass per set size).
  /// calibrated = false returns the raw network output (made convex). Counts how many raw
  /// outputs needed the convex-hull repair in *repaired if given.
  std::vector<ConvexPolygon> generate(const std::vector<const Samples*>& samples,
                                      const std::vector<double>& alphas, bool calibrated = true,
                                      int* repaired = nullptr) const;

  struct Impl;
  explicit NnModel(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

/// Options of nn (docs/learning.md).
struct NnOptions {
  /// Model file or name (findModel); empty: the shipped model of `family` and `protocol`.
  std::string model;
  /// The family the model must be trained for (empty: any, with a model file given).
  std::string family;
  std::string protocol = "family";  ///< which shipped model of the family: paper or family
  bool any_family = false;          ///< accept a model of another family (to measure transfer)
  /// Refuse a space that holds far less of its own input than the model's spaces do on its own
  /// family (FitRecord); off: an expert's override.
  bool fit_check = true;
  /// Folders a model name is looked for in before the installed ones (modelSearchPath): the
  /// program's (the CLI passes OBSPACE_MODEL_DIR's).
  std::vector<std::filesystem::path> model_dirs;
  /// More model files or names (an ensemble, docs/learning.md "Ensembles"): nn's space is then the
  /// Minkowski mean of every model's calibrated space, the model's first. Each must be of the
  /// model's family, protocol and accepted sample counts. Empty: the model alone.
  std::vector<std::string> ensemble;
};

/// Thrown when a model's space does not fit the samples it was made from (the fit check).
class ModelMismatch : public InvalidInput {
 public:
  using InvalidInput::InvalidInput;
};

/// nn: the registered learned generator. Throws InvalidInput at construction if the model is
/// missing or corrupt, trained for another family than options.family (unless any_family), or
/// has no fit record while fit_check is on.
class NnGenerator final : public Generator {
 public:
  explicit NnGenerator(const NnOptions& options);
  /// A model in memory (fit_check applies as in options).
  explicit NnGenerator(NnModelPtr model, bool fit_check = true);
  /// An ensemble in memory: the Minkowski mean of the models' calibrated spaces (at least one
  /// model; all of one family, protocol and accepted counts). The fit check refuses below the
  /// most lenient member's fitThreshold.
  explicit NnGenerator(std::vector<NnModelPtr> models, bool fit_check = true);
  /// The calibrated space; throws ModelMismatch when fit_check is on and the space holds less of
  /// the samples than model().fitThreshold(alpha).
  ConvexPolygon generate(const Samples& samples, double alpha) const override;
  /// The calibrated spaces of every set in one forward pass per set size, each fit-checked as
  /// generate() checks it.
  std::vector<ObstacleSpace> generateSpaces(const std::vector<const Samples*>& sets,
                                            double alpha) const override;
  bool batches() const override { return true; }
  std::string_view name() const override { return "nn"; }
  /// method nn, the model's checksum, family and protocol (its file name noted, not compared);
  /// an ensemble adds each other member's, nested as member2, member3, ... in order.
  Identity identity() const override;
  Eigen::Index minSamples() const override;
  Eigen::Index maxSamples() const override { return model().acceptedCounts().second; }
  /// The (first) model.
  const NnModel& model() const { return *models_.front(); }
  /// Every model: the first, then the ensemble's others.
  const std::vector<NnModelPtr>& models() const { return models_; }

 private:
  // The space, or ModelMismatch when fit_check is on and it holds too little of its samples.
  ConvexPolygon checked(ConvexPolygon space, const Samples& samples, double alpha) const;
  // Every model's calibrated spaces of the sets, averaged (Minkowski mean) for an ensemble.
  std::vector<ConvexPolygon> meanSpaces(const std::vector<const Samples*>& sets,
                                        double alpha) const;

  std::vector<NnModelPtr> models_;  // never empty
  bool fit_check_ = true;
};

/// Registers the learned generator `nn` in the registry (its factory reads NnOptions: keys model,
/// family, protocol, any_family, fit_check) with the program's model folders (NnOptions::
/// model_dirs); the only way `nn` enters a registry. Throws InvalidInput if it has `nn` already.
void registerLearnedGenerators(GeneratorRegistry& registry,
                               std::vector<std::filesystem::path> model_dirs = {});

/// File name of a shipped model: <family>_<protocol>.obsnn.
std::string shippedModelName(const std::string& family, const std::string& protocol);

/// The folders a model name is looked for in, in order (docs/learning.md): `first` (the program's,
/// for example the CLI's OBSPACE_MODEL_DIR), then <prefix>/share/obspace/models where <prefix> is
/// the folder above the one holding the loaded obspace code (an installed or relocated copy, and
/// the build tree: build/lib or build/bin), then the configured install prefix's
/// share/obspace/models. Reads no environment variable.
std::vector<std::filesystem::path> modelSearchPath(
    const std::vector<std::filesystem::path>& first = {});

/// Finds a model. A name containing a '/' is an explicit path (an error if no file is there); a
/// bare name is taken as it is when such a file exists in the working folder, else looked for in
/// each folder of modelSearchPath(first). Throws MissingFile naming every folder looked in when
/// none has it.
std::filesystem::path findModel(const std::string& name,
                                const std::vector<std::filesystem::path>& first = {});

/// One shipped model as found: its file name, the file (empty: not in the search path) and the
/// identity of the nn generator it makes (empty when not found or when the file does not load).
struct ShippedModel {
  std::string name;  ///< <family>_<protocol>.obsnn
  std::filesystem::path path;
  std::optional<Identity> identity;
  std::string error;  ///< why a file that was found does not load ("" otherwise)
};

/// The shipped models of the families (protocols paper and family, in that order per family),
/// each looked for as findModel does (what `obspace models` and obspace.models() list).
std::vector<ShippedModel> shippedModels(const std::vector<std::string>& families,
                                        const std::vector<std::filesystem::path>& first = {});

/// findModel(shippedModelName(family, protocol), first).
std::filesystem::path shippedModelPath(const std::string& family, const std::string& protocol,
                                       const std::vector<std::filesystem::path>& first = {});

}  // namespace obspace
