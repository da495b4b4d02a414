#include "optimize/fit.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "optimize/scene_at.h"

namespace vg {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double mean_square(const Image& a, const Image& b) {
  double s = 0;
  for (size_t i = 0; i < a.values().size(); ++i) s += std::pow(a.values()[i] - b.values()[i], 2);
  return s / double(a.values().size());
}

// d(image)/d(x_i) for every parameter, from one estimator run about the scene at x (its passes carry up to
// kMaxJetWidth of the parameters each). A scale parameter about the scaled scene moves points by
// (1 + x_i)(p − c) per unit, the pose map by (p − c): divide by 1 + x_i.
// With several views, one request per view and each column stacked like the target.
// The request of view k's scene for the problem's parameters (found by name in that scene), spp, seed + k.
EstimateRequest view_request(const FitProblem& p, const Scene& in_view, size_t k) {
  EstimateRequest req;
  req.scene = &in_view;
  // By name through one index: find_parameter lists the scene's parameters at every call, which for a
  // 64² map with a 128² texture (20,480 parameters) made this lookup O(K²), minutes per step.
  const std::vector<Parameter> all = list_parameters(in_view);
  std::unordered_map<std::string_view, size_t> index;
  for (size_t i = 0; i < all.size(); ++i) index.emplace(all[i].name, i);
  for (const Parameter& base_param : p.params) {
    const auto found = index.find(base_param.name);
    req.params.push_back(found != index.end() ? all[found->second]
                                              : find_parameter(in_view, base_param.name));
  }
  req.spp = p.spp;
  req.seed = p.seed + k;
  req.tiles = p.tiles;
  req.options = p.options;
  return req;
}

std::vector<Image> jacobian_images(const FitProblem& p, const Scene& at_x, const std::vector<double>& x) {
  const size_t views = std::max<size_t>(1, p.views.size());
  std::vector<std::vector<Image>> per_view(p.params.size());
  for (size_t k = 0; k < views; ++k) {
    const Scene in_view = scene_in_view(p, at_x, k);
    std::vector<Image> g = run_estimator(find_estimator(p.estimator), view_request(p, in_view, k)).gradients;
    for (size_t i = 0; i < g.size(); ++i) per_view[i].push_back(std::move(g[i]));
  }
  std::vector<Image> columns;
  for (auto& images : per_view) columns.push_back(views == 1 ? std::move(images[0]) : stack_images(images));
  for (size_t i = 0; i < p.params.size(); ++i)
    if (p.params[i].kind == ParamKind::kObjectScale)
      for (double& v : columns[i].values()) v /= 1 + x[i];
  return columns;
}

// ∂(½‖r‖²)/∂x_i = Σ_r r ∂r/∂x_i for every parameter from one adjoint pass per view, the residual image r
// (views stacked as the target) being the adjoint: the same sums as Jacobian columns contracted with r,
// without K gradient images (docs/design.md § Adjoint gradients). Scale parameters as jacobian_images.
std::vector<double> loss_gradient(const FitProblem& p, const Scene& at_x, const std::vector<double>& x,
                                  const Image& residual) {
  const size_t views = std::max<size_t>(1, p.views.size());
  std::vector<double> g(p.params.size(), 0.0);
  for (size_t k = 0; k < views; ++k) {
    const Scene in_view = scene_in_view(p, at_x, k);
    const int w = in_view.camera.width, h = in_view.camera.height;
    Image adjoint(w, h);
    const size_t at = k * adjoint.values().size();
    std::copy(residual.values().begin() + at, residual.values().begin() + at + adjoint.values().size(),
              adjoint.values().begin());
    EstimateRequest req = view_request(p, in_view, k);
    req.adjoint = &adjoint;
    const std::vector<double> view_g = run_estimator(find_estimator(p.estimator), req).adjoint_gradient;
    for (size_t i = 0; i < g.size(); ++i) g[i] += view_g[i];
  }
  for (size_t i = 0; i < p.params.size(); ++i)
    if (p.params[i].kind == ParamKind::kObjectScale) g[i] /= 1 + x[i];
  return g;
}

// Mean luminance (Rec. 709 weights) of an RGB image.
double mean_luminance(const Image& img) {
  double s = 0;
  const auto& v = img.values();
  for (size_t i = 0; i + 2 < v.size(); i += 3) s += 0.2126 * v[i] + 0.7152 * v[i + 1] + 0.0722 * v[i + 2];
  return s / double(v.size() / 3);
}

// The render the residuals compare: with match_mean_luminance, scaled so that its mean luminance is the
// target's (`scale` receives the factor, 1 otherwise).
Image compared_render(const FitProblem& p, const Scene& at_x, double* scale = nullptr) {
  Image img = render_for_fit(p, at_x);
  double s = 1;
  if (p.match_mean_luminance) {
    const double m = mean_luminance(img);
    s = m > 0 ? mean_luminance(p.target) / m : 1.0;
    for (double& v : img.values()) v *= s;
  }
  if (scale) *scale = s;
  return img;
}

// The residual image at_x's render less the target.
Image residual_of(const Image& img, const Image& target) {
  Image r = img;
  for (size_t i = 0; i < r.values().size(); ++i) r.values()[i] -= target.values()[i];
  return r;
}

// The adjoint the loss gradient contracts with: the residual of a render compared_render scaled by `scale`,
// times that scale (∂(s·img)/∂x with the luminance scale s held, as a re-estimated intensity).
Image scaled_adjoint(const Image& residual, double scale) {
  Image a = residual;
  for (double& v : a.values()) v *= scale;
  return a;
}

class RenderCost : public ceres::CostFunction {
 public:
  explicit RenderCost(const FitProblem& p) : p_(p) {
    set_num_residuals(int(p.target.values().size()));
    mutable_parameter_block_sizes()->push_back(int(p.params.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::vector<double> x(parameters[0], parameters[0] + p_.params.size());
    const Scene at_x = scene_at(*p_.base, p_.params, x);
    double scale = 1;
    const Image img = compared_render(p_, at_x, &scale);
    const auto& t = p_.target.values();
    for (size_t r = 0; r < t.size(); ++r) residuals[r] = img.values()[r] - t[r];
    if (jacobians && jacobians[0]) {
      const std::vector<Image> J = jacobian_images(p_, at_x, x);
      const size_t n = p_.params.size();
      for (size_t r = 0; r < t.size(); ++r)
        for (size_t i = 0; i < n; ++i) jacobians[0][r * n + i] = scale * J[i].values()[r];
    }
    return true;
  }

 private:
  const FitProblem& p_;
};

// The prior's residuals P·x, linear: the Jacobian is P itself.
class PriorCost : public ceres::CostFunction {
 public:
  explicit PriorCost(const Eigen::SparseMatrix<double>& P) : P_(P) {
    set_num_residuals(int(P.rows()));
    mutable_parameter_block_sizes()->push_back(int(P.cols()));
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Eigen::Map<const Eigen::VectorXd> x(parameters[0], P_.cols());
    Eigen::Map<Eigen::VectorXd>(residuals, P_.rows()) = P_ * x;
    if (jacobians && jacobians[0])
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
          jacobians[0], P_.rows(), P_.cols()) = Eigen::MatrixXd(P_);
    return true;
  }

 private:
  const Eigen::SparseMatrix<double>& P_;
};

class Recorder : public ceres::IterationCallback {
 public:
  Recorder(const FitProblem& p, const double* x, const FitObserver& observe, FitResult& out)
      : p_(p), x_(x), observe_(observe), out_(out), t0_(Clock::now()) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    FitIteration it;
    it.iteration = s.iteration;
    it.x.assign(x_, x_ + p_.params.size());
    // A rejected step leaves x where it was; Ceres reports the cost of the rejected candidate, so the
    // curve keeps the loss at x instead.
    it.loss =
        s.step_is_successful || out_.iterations.empty() ? image_loss(s.cost) : out_.iterations.back().loss;
    it.param_error = parameter_error(p_, it.x);
    it.time_s = seconds_since(t0_);
    out_.iterations.push_back(it);
    if (observe_) observe_(it, scene_at(*p_.base, p_.params, it.x));
    return ceres::SOLVER_CONTINUE;
  }

 private:
  // The mean squared pixel difference at x: Ceres' cost less the prior's ½‖P x‖².
  double image_loss(double cost) const {
    if (p_.prior.size() > 0) {
      const Eigen::Map<const Eigen::VectorXd> x(x_, p_.params.size());
      cost -= 0.5 * (p_.prior * x).squaredNorm();
    }
    return 2 * cost / double(p_.target.values().size());
  }

  const FitProblem& p_;
  const double* x_;
  const FitObserver& observe_;
  FitResult& out_;
  Clock::time_point t0_;
};

}  // namespace

FitResult fit_stage(const Solver& solve, const FitProblem& stage, int iterations, FitResult& all,
                    const FitObserver& observe) {
  const bool later = !all.iterations.empty();
  const int iteration_offset = later ? all.iterations.back().iteration : 0;
  const double time_offset = later ? all.iterations.back().time_s : 0;
  auto renumber = [&](FitIteration it) {
    it.iteration += iteration_offset;
    it.time_s += time_offset;
    return it;
  };
  // The warm-up is for a refined start (FitProblem::rate_warmup): the first stage's steps are whole.
  FitProblem p = stage;
  if (!later) p.rate_warmup = 0;
  FitResult r = solve(p, iterations, [&](const FitIteration& it, const Scene& at) {
    if ((!later || it.iteration > 0) && observe) observe(renumber(it), at);
  });
  for (const FitIteration& it : r.iterations)
    if (!later || it.iteration > 0) all.iterations.push_back(renumber(it));
  return r;
}

int stage_budget(FitProblem& stage, const std::vector<int>& iterations, size_t k) {
  if (!(stage.time_budget_s > 0)) return iterations.at(k);
  double total = 0;
  for (int n : iterations) total += n;
  stage.time_budget_s *= iterations.at(k) / total;
  stage.planned_steps = iterations.at(k);
  return 1000000;
}

double equal_travel_factor(double elapsed_s, int steps, double time_budget_s, int planned_steps) {
  return (elapsed_s / steps) / (time_budget_s / planned_steps);
}

std::vector<double> fit_loss_gradient(const FitProblem& p, const std::vector<double>& x) {
  const Scene at_x = scene_at(*p.base, p.params, x);
  double scale = 1;
  const Image img = compared_render(p, at_x, &scale);
  return loss_gradient(p, at_x, x, scaled_adjoint(residual_of(img, p.target), scale));
}

std::vector<Image> fit_jacobian(const FitProblem& p, const std::vector<double>& x) {
  return jacobian_images(p, scene_at(*p.base, p.params, x), x);
}

Scene scene_in_view(const FitProblem& p, const Scene& scene, size_t k) {
  if (p.views.empty()) return scene;
  Scene s = scene;
  const int w = s.camera.width, h = s.camera.height;
  s.camera = p.views.at(k);
  s.camera.width = w, s.camera.height = h;
  return s;
}

Image stack_images(const std::vector<Image>& images) {
  int height = 0;
  for (const Image& im : images) {
    if (im.width() != images.front().width()) throw std::invalid_argument("stack_images: widths differ");
    height += im.height();
  }
  Image out(images.front().width(), height);
  size_t at = 0;
  for (const Image& im : images) {
    std::copy(im.values().begin(), im.values().end(), out.values().begin() + at);
    at += im.values().size();
  }
  return out;
}

Image render_for_fit(const FitProblem& p, const Scene& scene) {
  const size_t views = std::max<size_t>(1, p.views.size());
  std::vector<Image> images;
  for (size_t k = 0; k < views; ++k) {
    const Scene in_view = scene_in_view(p, scene, k);
    EstimateRequest req;
    req.scene = &in_view;
    req.spp = p.spp;
    req.seed = p.seed + k;
    req.tiles = p.tiles;
    images.push_back(run_estimator(find_estimator("none"), req).primal);
  }
  return views == 1 ? std::move(images[0]) : stack_images(images);
}

double parameter_error(const FitProblem& p, const std::vector<double>& x) {
  if (p.error) return p.error(x);
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i) s += std::pow(x[i] / p.start[i], 2);
  return std::sqrt(s / double(x.size()));
}

FitResult fit_levenberg_marquardt(const FitProblem& p, int iterations, const FitObserver& observe) {
  std::vector<double> x = p.start;
  FitResult result;
  ceres::Problem problem;
  problem.AddResidualBlock(new RenderCost(p), nullptr, x.data());
  if (p.prior.size() > 0) {
    if (p.prior.cols() != Eigen::Index(x.size()))
      throw std::invalid_argument("fit: prior needs one column per parameter");
    problem.AddResidualBlock(new PriorCost(p.prior), nullptr, x.data());
  }
  Recorder recorder(p, x.data(), observe, result);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = iterations;
  options.update_state_every_iteration = true;  // the recorder reads x after every iteration
  options.callbacks.push_back(&recorder);
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;  // the renders are parallel already
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  result.report = summary.BriefReport();
  return result;
}

FitResult fit_adam(const FitProblem& p, int iterations, double learning_rate, const FitObserver& observe) {
  const size_t n = p.params.size();
  std::vector<double> x = p.start, m(n, 0), v(n, 0);
  const double b1 = 0.9, b2 = 0.999;
  FitResult result;
  const auto t0 = Clock::now();
  double observed_s = 0;  // spent in the observer, not stepping
  const bool equal_travel = p.equal_travel && p.time_budget_s > 0;
  const int planned = p.planned_steps > 0 ? p.planned_steps : iterations;
  double travel = 1;  // equal_travel's factor at the last step
  for (int k = 0;; ++k) {
    FitProblem step = p;  // the iteration's seed
    if (p.fresh_seeds) step.seed = p.seed + uint64_t(k);
    const Scene at_x = scene_at(*p.base, p.params, x);
    double scale = 1;
    const Image img = compared_render(step, at_x, &scale);
    FitIteration it;
    it.iteration = k;
    it.x = x;
    it.loss = mean_square(img, p.target);
    it.param_error = parameter_error(p, x);
    it.time_s = seconds_since(t0) - observed_s;
    result.iterations.push_back(it);
    const auto observe_start = Clock::now();
    if (observe) observe(it, at_x);
    observed_s += seconds_since(observe_start);
    const bool over_budget = p.time_budget_s > 0 && it.time_s >= p.time_budget_s;
    if (k == iterations || over_budget) break;
    const std::vector<double> image_gradient =
        loss_gradient(step, at_x, x, scaled_adjoint(residual_of(img, p.target), scale));
    Eigen::VectorXd prior_gradient = Eigen::VectorXd::Zero(Eigen::Index(n));  // Pᵀ P x
    if (p.prior.size() > 0)
      prior_gradient =
          p.prior.transpose() * (p.prior * Eigen::Map<const Eigen::VectorXd>(x.data(), Eigen::Index(n)));
    // The rate's progress through its decay: over the time budget if there is one, else the iterations.
    const double progress = p.time_budget_s > 0 ? std::min(1.0, it.time_s / p.time_budget_s)
                                                : double(k) / std::max(1, iterations - 1);
    // With equal_travel, the steps so far (this one's gradient included) set how long each must be.
    if (equal_travel)
      travel = equal_travel_factor(seconds_since(t0) - observed_s, k + 1, p.time_budget_s, planned);
    const double warmup = p.rate_warmup > 0 ? std::min(1.0, double(k + 1) / p.rate_warmup) : 1.0;
    const double rate = learning_rate * travel * std::pow(p.rate_decay, progress);
    for (size_t i = 0; i < n; ++i) {
      const bool warmed = !p.rate_warmup_texels_only || p.params[i].kind == ParamKind::kAlbedoTexel;
      const double g = prior_gradient[Eigen::Index(i)] + image_gradient[i];
      m[i] = b1 * m[i] + (1 - b1) * g;
      v[i] = b2 * v[i] + (1 - b2) * g * g;
      const double mh = m[i] / (1 - std::pow(b1, k + 1)), vh = v[i] / (1 - std::pow(b2, k + 1));
      const double unit = p.scale.empty() ? std::abs(p.start[i]) : p.scale[i];
      x[i] -= (warmed ? warmup : 1.0) * rate * unit * mh / (std::sqrt(vh) + 1e-12);
    }
  }
  result.report = "Adam, " + std::to_string(result.iterations.back().iteration) + " iterations" +
                  (p.time_budget_s > 0 ? " in a budget of " + std::to_string(p.time_budget_s) + " s" : "") +
                  ", learning rate " + std::to_string(learning_rate) +
                  (equal_travel ? " × " + std::to_string(travel) + " for equal travel" : "");
  return result;
}

namespace {

// ½‖r‖² (+ ½‖P x‖²) and its gradient from the adjoint pass, for Ceres' gradient-only solvers.
class LossFunction : public ceres::FirstOrderFunction {
 public:
  explicit LossFunction(const FitProblem& p) : p_(p) {}
  int NumParameters() const override { return int(p_.params.size()); }
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const std::vector<double> x(parameters, parameters + p_.params.size());
    const Scene at_x = scene_at(*p_.base, p_.params, x);
    double scale = 1;
    const Image r = residual_of(compared_render(p_, at_x, &scale), p_.target);
    double c = 0;
    for (double v : r.values()) c += 0.5 * v * v;
    const Eigen::Map<const Eigen::VectorXd> xv(parameters, Eigen::Index(x.size()));
    if (p_.prior.size() > 0) c += 0.5 * (p_.prior * xv).squaredNorm();
    *cost = c;
    if (gradient) {
      const std::vector<double> g = loss_gradient(p_, at_x, x, scaled_adjoint(r, scale));
      Eigen::VectorXd prior_gradient = Eigen::VectorXd::Zero(Eigen::Index(x.size()));
      if (p_.prior.size() > 0) prior_gradient = p_.prior.transpose() * (p_.prior * xv);
      for (size_t i = 0; i < x.size(); ++i) gradient[i] = g[i] + prior_gradient[Eigen::Index(i)];
    }
    return true;
  }

 private:
  const FitProblem& p_;
};

}  // namespace

FitResult fit_lbfgs(const FitProblem& p, int iterations, const FitObserver& observe) {
  if (p.prior.size() > 0 && p.prior.cols() != Eigen::Index(p.params.size()))
    throw std::invalid_argument("fit: prior needs one column per parameter");
  std::vector<double> x = p.start;
  FitResult result;
  Recorder recorder(p, x.data(), observe, result);
  ceres::GradientProblem problem(new LossFunction(p));
  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = iterations;
  options.update_state_every_iteration = true;  // the recorder reads x after every iteration
  options.callbacks.push_back(&recorder);
  options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, x.data(), &summary);
  result.report = summary.BriefReport();
  return result;
}

}  // namespace vg
