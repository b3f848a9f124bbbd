#include "studio_app/export/motion_filter.h"

#include "common/input_error.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>

namespace hullcap::exporting {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Complex = std::complex<double>;

// Coefficients of prod_k (x - r_k), highest power first (numpy.poly).
std::vector<Complex> Poly(const std::vector<Complex>& roots) {
  std::vector<Complex> c = {1.0};
  for (const Complex& r : roots) {
    std::vector<Complex> n(c.size() + 1, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      n[i] += c[i];
      n[i + 1] -= r * c[i];
    }
    c = n;
  }
  return c;
}

// Direct form II transposed, with initial state z (length max(len a, len b) - 1), as scipy.signal.lfilter.
std::vector<double> LFilter(const IirFilter& f, const std::vector<double>& x, std::vector<double> z) {
  const std::size_t n = f.a.size();
  std::vector<double> y(x.size());
  for (std::size_t t = 0; t < x.size(); ++t) {
    const double out = f.b[0] * x[t] + (n > 1 ? z[0] : 0.0);
    for (std::size_t i = 0; i + 1 < n; ++i)
      z[i] = f.b[i + 1] * x[t] - f.a[i + 1] * out + (i + 2 < n ? z[i + 1] : 0.0);
    y[t] = out;
  }
  return y;
}

// The state of a filter that has seen a constant 1 forever (scipy.signal.lfilter_zi).
std::vector<double> SteadyState(const IirFilter& f) {
  const int n = int(f.a.size()) - 1;
  if (n <= 0) return {};
  Eigen::MatrixXd m = Eigen::MatrixXd::Identity(n, n);
  // I - companion(a)^T: companion has -a[1:] on its first row and ones below the diagonal.
  for (int j = 0; j < n; ++j) m(j, 0) += f.a[std::size_t(j + 1)];
  for (int i = 1; i < n; ++i) m(i - 1, i) -= 1.0;
  Eigen::VectorXd rhs(n);
  for (int i = 0; i < n; ++i) rhs[i] = f.b[std::size_t(i + 1)] - f.a[std::size_t(i + 1)] * f.b[0];
  const Eigen::VectorXd zi = m.colPivHouseholderQr().solve(rhs);
  return std::vector<double>(zi.data(), zi.data() + n);
}

Eigen::Vector3d Log(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.w() < 0 ? Eigen::Quaterniond(-q_in.coeffs()) : q_in;
  const double s = q.vec().norm();
  if (s < 1e-12) return 2.0 * q.vec();  // first order near the identity
  return (2.0 * std::atan2(s, q.w()) / s) * q.vec();
}

Eigen::Quaterniond Exp(const Eigen::Vector3d& v) {
  const double a = v.norm();
  if (a < 1e-12) return Eigen::Quaterniond(1.0, 0.5 * v.x(), 0.5 * v.y(), 0.5 * v.z()).normalized();
  const Eigen::Vector3d axis = v / a;
  return Eigen::Quaterniond(Eigen::AngleAxisd(a, axis));
}

// The chordal L2 mean of unit quaternions: the principal eigenvector of sum q q^T (sign-free).
Eigen::Quaterniond ChordalMean(const std::vector<Eigen::Quaterniond>& q) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  for (const auto& r : q) m += r.coeffs() * r.coeffs().transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(m);
  Eigen::Vector4d c = es.eigenvectors().col(3);  // eigenvalues ascending
  if (c.dot(q.front().coeffs()) < 0) c = -c;
  Eigen::Quaterniond mean;
  mean.coeffs() = c.normalized();
  return mean;
}

constexpr int kSpikeHalfWindow = 3;

// Per sample of a run: whether it lies farther than `limit` from the medoid of the 2w+1 samples
// around it (the window is shifted inwards at the ends of the run).
template <typename T, typename Dist>
std::vector<bool> Spikes(const std::vector<T>& x, double limit, Dist dist) {
  const int n = int(x.size()), w = kSpikeHalfWindow;
  std::vector<bool> spike(x.size(), false);
  if (n < 2 * w + 1 || !(limit > 0)) return spike;
  for (int t = 0; t < n; ++t) {
    const int lo = std::clamp(t - w, 0, n - 2 * w - 1);
    int medoid = t;
    double best = 1e300;
    for (int a = lo; a <= lo + 2 * w; ++a) {
      double sum = 0;
      for (int b = lo; b <= lo + 2 * w; ++b) sum += dist(x[std::size_t(a)], x[std::size_t(b)]);
      if (sum < best) best = sum, medoid = a;
    }
    spike[std::size_t(t)] = dist(x[std::size_t(t)], x[std::size_t(medoid)]) > limit;
    // Near an end the window cannot be centred, and motion alone puts the sample away from the
    // medoid: there a spike must also jump from its neighbour towards the middle.
    if (t < w) spike[std::size_t(t)] = spike[std::size_t(t)] && dist(x[std::size_t(t)], x[std::size_t(t + 1)]) > limit;
    if (t >= n - w) spike[std::size_t(t)] = spike[std::size_t(t)] && dist(x[std::size_t(t)], x[std::size_t(t - 1)]) > limit;
  }
  return spike;
}

// Replaces the marked samples by interpolating the nearest unmarked ones at their times `at`
// (holding at the ends).
template <typename T, typename Lerp>
int ReplaceSpikes(std::vector<T>& x, const std::vector<bool>& spike, const std::vector<int>& at, Lerp lerp) {
  const int n = int(x.size());
  int replaced = 0;
  for (int t = 0; t < n; ++t) {
    if (!spike[std::size_t(t)]) continue;
    int a = t - 1, b = t + 1;
    while (a >= 0 && spike[std::size_t(a)]) --a;
    while (b < n && spike[std::size_t(b)]) ++b;
    if (a < 0 && b >= n) return 0;  // nothing good to interpolate from
    if (a < 0) x[std::size_t(t)] = x[std::size_t(b)];
    else if (b >= n) x[std::size_t(t)] = x[std::size_t(a)];
    else {
      const double ta = at[std::size_t(a)], tb = at[std::size_t(b)];
      x[std::size_t(t)] = lerp(x[std::size_t(a)], x[std::size_t(b)], (at[std::size_t(t)] - ta) / (tb - ta));
    }
    ++replaced;
  }
  return replaced;
}

std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

const char* ToString(GapPolicy p) { return p == GapPolicy::kBridge ? "bridge" : "keep"; }

bool ParseGapPolicy(const std::string& s, GapPolicy* out) {
  if (s == "bridge") *out = GapPolicy::kBridge;
  else if (s == "keep") *out = GapPolicy::kKeep;
  else return false;
  return true;
}

std::string MotionFilterOptions::Check(double fps) const {
  if (order < 1 || order > 8) return "filter order must be between 1 and 8";
  if (!(fps > 0)) return "the clip's frame rate must be positive to filter it";
  if (!(cutoff_hz > 0)) return "filter cutoff must be positive (Hz)";
  if (cutoff_hz >= 0.5 * fps)
    return Fmt("filter cutoff %.3g Hz is not below the Nyquist frequency: %.3g Hz, half the %.3g fps frame rate",
               cutoff_hz, 0.5 * fps, fps);
  if (!(max_bridge_seconds >= 0)) return "max_bridge_seconds must be zero or positive";
  if (!(spike_deg >= 0 && spike_deg <= 180)) return "spike_deg must be within 0 .. 180 degrees (0 = off)";
  if (!(spike_m >= 0)) return "spike_m must be zero (off) or positive";
  return {};
}

IirFilter ButterworthLowPass(int order, double cutoff_hz, double sample_hz) {
  if (order < 1 || order > 8) throw InputError("Butterworth order must be between 1 and 8.");
  if (!(cutoff_hz > 0 && cutoff_hz < 0.5 * sample_hz))
    throw InputError(Fmt("a Butterworth cutoff of %.3g Hz needs to lie strictly between 0 and the Nyquist "
                         "frequency %.3g Hz.", cutoff_hz, 0.5 * sample_hz));
  // scipy: butter -> buttap -> lp2lp_zpk -> bilinear_zpk -> zpk2tf, on the normalised rate fs = 2.
  const double fs = 2.0;
  const double wn = cutoff_hz / (0.5 * sample_hz);
  const double warped = 2.0 * fs * std::tan(kPi * wn / fs);
  std::vector<Complex> poles;
  for (int m = -order + 1; m < order; m += 2) poles.push_back(-std::exp(Complex(0, kPi * m / (2.0 * order))) * warped);
  double gain = std::pow(warped, order);
  const double fs2 = 2.0 * fs;
  Complex denom = 1.0;
  std::vector<Complex> zpoles;
  for (const Complex& p : poles) {
    zpoles.push_back((fs2 + p) / (fs2 - p));
    denom *= (fs2 - p);
  }
  gain = (Complex(gain) / denom).real();
  const std::vector<Complex> zeros(std::size_t(order), Complex(-1.0));
  const std::vector<Complex> bz = Poly(zeros), az = Poly(zpoles);
  IirFilter f;
  for (const Complex& c : bz) f.b.push_back(gain * c.real());
  for (const Complex& c : az) f.a.push_back(c.real());
  return f;
}

int FiltFiltPadding(const IirFilter& f) { return 3 * int(std::max(f.a.size(), f.b.size())); }

std::vector<double> FiltFilt(const IirFilter& f, const std::vector<double>& x) {
  const int edge = FiltFiltPadding(f);
  const int n = int(x.size());
  if (n <= edge)
    throw InputError("filtfilt needs more than " + std::to_string(edge) + " samples; got " + std::to_string(n) + ".");
  std::vector<double> ext;
  ext.reserve(std::size_t(n + 2 * edge));
  for (int i = edge; i >= 1; --i) ext.push_back(2.0 * x[0] - x[std::size_t(i)]);
  ext.insert(ext.end(), x.begin(), x.end());
  for (int i = n - 2; i >= n - 1 - edge; --i) ext.push_back(2.0 * x[std::size_t(n - 1)] - x[std::size_t(i)]);
  const std::vector<double> zi = SteadyState(f);
  auto scaled = [&](double s) {
    std::vector<double> z = zi;
    for (double& v : z) v *= s;
    return z;
  };
  std::vector<double> y = LFilter(f, ext, scaled(ext.front()));
  std::reverse(y.begin(), y.end());
  y = LFilter(f, y, scaled(y.front()));
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + edge, y.begin() + edge + n);
}

std::vector<Eigen::Quaterniond> FiltFiltRotations(const IirFilter& f, const std::vector<Eigen::Quaterniond>& q_in) {
  std::vector<Eigen::Quaterniond> q;
  q.reserve(q_in.size());
  for (const auto& r : q_in) {
    Eigen::Quaterniond u = r.normalized();
    if (!q.empty() && u.coeffs().dot(q.back().coeffs()) < 0) u.coeffs() = -u.coeffs();
    q.push_back(u);
  }
  if (q.empty()) return q;
  const Eigen::Quaterniond ref = ChordalMean(q);
  const Eigen::Quaterniond ref_inv = ref.conjugate();
  std::vector<Eigen::Vector3d> v(q.size());
  for (std::size_t t = 0; t < q.size(); ++t) {
    v[t] = Log(ref_inv * q[t]);
    if (t == 0) continue;
    // The same rotation is (theta + 2 pi k) about the same axis: take the k nearest the previous
    // vector so that the curve is continuous when the motion passes 180 degrees from the mean.
    const double theta = v[t].norm();
    if (theta < 1e-9) continue;
    const Eigen::Vector3d axis = v[t] / theta;
    const double k = std::round((axis.dot(v[t - 1]) - theta) / (2.0 * kPi));
    v[t] = (theta + 2.0 * kPi * k) * axis;
  }
  std::vector<std::vector<double>> comp(3, std::vector<double>(q.size()));
  for (std::size_t t = 0; t < q.size(); ++t)
    for (int c = 0; c < 3; ++c) comp[std::size_t(c)][t] = v[t][c];
  for (auto& c : comp) c = FiltFilt(f, c);
  std::vector<Eigen::Quaterniond> out(q.size());
  for (std::size_t t = 0; t < q.size(); ++t) {
    out[t] = (ref * Exp(Eigen::Vector3d(comp[0][t], comp[1][t], comp[2][t]))).normalized();
    if (t > 0 && out[t].coeffs().dot(out[t - 1].coeffs()) < 0) out[t].coeffs() = -out[t].coeffs();
  }
  return out;
}

int MinimumRunFrames(const MotionFilterOptions& options) { return 3 * (options.order + 1) + 1; }

std::string MotionFilterResult::Summary() const {
  std::string s = "filtered " + std::to_string(frames_filtered) + " frames in " + std::to_string(runs_filtered) +
                  " runs (" + std::to_string(frames_bridged) + " bridged, " + std::to_string(frames_poor_dropped) +
                  " poor fits filtered over, " + std::to_string(frames_left_raw) +
                  " left unfiltered in short runs, " + std::to_string(frames_invalid) + " without a pose; " +
                  std::to_string(rotations_despiked) + " joint rotations and " + std::to_string(roots_despiked) +
                  " root positions replaced as spikes)";
  for (const std::string& n : notes) s += "\n  " + n;
  return s;
}

MotionFilterResult FilterClip(const AnimationClip& clip, const MotionFilterOptions& options) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot filter the motion: " + err);
  if (const std::string err = options.Check(clip.fps); !err.empty()) throw InputError("filter options: " + err);
  const IirFilter f = ButterworthLowPass(options.order, options.cutoff_hz, clip.fps);
  MotionFilterResult res;
  res.clip = clip;
  std::vector<ClipFrame>& frames = res.clip.frames;
  const int n = int(frames.size());
  const std::size_t joints = clip.joints.size();
  const int max_gap = options.gaps == GapPolicy::kBridge ? int(std::floor(options.max_bridge_seconds * clip.fps + 1e-9)) : 0;

  if (!options.filter_poor)
    for (ClipFrame& f : frames)
      if (f.valid && f.status.rfind("poor", 0) == 0) {
        f.valid = false;
        ++res.frames_poor_dropped;
      }

  // Spikes, before anything is interpolated from them: over the tracked frames in order, a gap
  // short enough to bridge does not separate neighbours (a poor frame dropped above leaves one).
  const double spike_rad = options.spike_deg * kPi / 180.0;
  const int bridgeable = int(std::floor(options.max_bridge_seconds * clip.fps + 1e-9));
  std::vector<int> spikes_at(std::size_t(n), 0);
  for (int start = 0; start < n;) {
    if (!frames[std::size_t(start)].valid) {
      ++start;
      continue;
    }
    std::vector<int> at;  // frame indices of this stretch
    int end = start;
    for (int last = start; end < n; ++end) {
      if (!frames[std::size_t(end)].valid) continue;
      if (end - last - 1 > bridgeable) break;
      at.push_back(end);
      last = end;
    }
    const std::size_t len = at.size();
    std::vector<Eigen::Vector3d> root(len);
    for (std::size_t i = 0; i < len; ++i) root[i] = frames[std::size_t(at[i])].root_position;
    const std::vector<bool> root_spike =
        Spikes(root, options.spike_m, [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm(); });
    res.roots_despiked += ReplaceSpikes(root, root_spike, at, [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double s) {
      return Eigen::Vector3d((1 - s) * a + s * b);
    });
    for (std::size_t i = 0; i < len; ++i) {
      frames[std::size_t(at[i])].root_position = root[i];
      spikes_at[std::size_t(at[i])] += root_spike[i] ? 1 : 0;
    }
    for (std::size_t j = 0; j < joints; ++j) {
      std::vector<Eigen::Quaterniond> q(len);
      for (std::size_t i = 0; i < len; ++i) q[i] = frames[std::size_t(at[i])].world_rotation[j];
      const std::vector<bool> spike = Spikes(q, spike_rad, [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
        return a.angularDistance(b);
      });
      res.rotations_despiked += ReplaceSpikes(q, spike, at, [](const Eigen::Quaterniond& a, const Eigen::Quaterniond& b, double s) {
        return a.slerp(s, b);
      });
      for (std::size_t i = 0; i < len; ++i) {
        frames[std::size_t(at[i])].world_rotation[j] = q[i];
        spikes_at[std::size_t(at[i])] += spike[i] ? 1 : 0;
      }
    }
    start = end;
  }
  {
    int listed = 0, more = 0;
    for (int i = 0; i < n; ++i) {
      if (!spikes_at[std::size_t(i)]) continue;
      if (listed++ < 10)
        res.notes.push_back("frame " + std::to_string(frames[std::size_t(i)].frame) + ": " +
                            std::to_string(spikes_at[std::size_t(i)]) + " spike(s) replaced by interpolation");
      else
        ++more;
    }
    if (more) res.notes.push_back("... and " + std::to_string(more) + " more frames with spikes");
  }

  // Bridge: fill short gaps between two valid frames, then treat them as valid.
  std::vector<bool> usable(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) usable[std::size_t(i)] = frames[std::size_t(i)].valid;
  if (options.gaps == GapPolicy::kBridge) {
    int last = -1;
    for (int i = 0; i < n; ++i) {
      if (!frames[std::size_t(i)].valid) continue;
      const int gap = last < 0 ? 0 : i - last - 1;
      if (last >= 0 && gap > 0) {
        if (gap <= max_gap) {
          const ClipFrame& a = frames[std::size_t(last)];
          const ClipFrame& b = frames[std::size_t(i)];
          for (int k = last + 1; k < i; ++k) {
            const double s = double(k - last) / double(i - last);
            ClipFrame& g = frames[std::size_t(k)];
            g.root_position = (1 - s) * a.root_position + s * b.root_position;
            g.world_rotation.resize(joints);
            for (std::size_t j = 0; j < joints; ++j) g.world_rotation[j] = a.world_rotation[j].slerp(s, b.world_rotation[j]);
            g.valid = true;
            g.status = "bridged: " + g.status;
            usable[std::size_t(k)] = true;
            ++res.frames_bridged;
          }
        } else {
          res.notes.push_back("frames " + std::to_string(frames[std::size_t(last + 1)].frame) + "-" +
                              std::to_string(frames[std::size_t(i - 1)].frame) + ": a gap of " + std::to_string(gap) +
                              " frames is longer than " + Fmt("%.3g", options.max_bridge_seconds) +
                              " s and stays a gap");
        }
      }
      last = i;
    }
  }

  // Filter every run of usable frames as one signal.
  const int min_run = MinimumRunFrames(options);
  for (int start = 0; start < n;) {
    if (!usable[std::size_t(start)]) {
      ++start;
      continue;
    }
    int end = start;
    while (end < n && usable[std::size_t(end)]) ++end;
    const int len = end - start;
    if (len < min_run) {
      res.frames_left_raw += len;
      res.notes.push_back("frames " + std::to_string(frames[std::size_t(start)].frame) + "-" +
                          std::to_string(frames[std::size_t(end - 1)].frame) + ": a run of " + std::to_string(len) +
                          " frames is shorter than the " + std::to_string(min_run) +
                          " the filter needs and is left unfiltered");
    } else {
      for (int axis = 0; axis < 3; ++axis) {
        std::vector<double> x(static_cast<std::size_t>(len));
        for (int i = 0; i < len; ++i) x[std::size_t(i)] = frames[std::size_t(start + i)].root_position[axis];
        x = FiltFilt(f, x);
        for (int i = 0; i < len; ++i) frames[std::size_t(start + i)].root_position[axis] = x[std::size_t(i)];
      }
      for (std::size_t j = 0; j < joints; ++j) {
        std::vector<Eigen::Quaterniond> q(static_cast<std::size_t>(len));
        for (int i = 0; i < len; ++i) q[std::size_t(i)] = frames[std::size_t(start + i)].world_rotation[j];
        q = FiltFiltRotations(f, q);
        for (int i = 0; i < len; ++i) frames[std::size_t(start + i)].world_rotation[j] = q[std::size_t(i)];
      }
      ++res.runs_filtered;
      res.frames_filtered += len;
    }
    start = end;
  }
  for (const ClipFrame& fr : frames) res.frames_invalid += fr.valid ? 0 : 1;
  return res;
}

}  // namespace hullcap::exporting
