#include "services/path/lib/time_parameterization.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <span>

#include "common/motion/motion_time.h"
#include "services/path/lib/blended_path.h"
#include "services/path/lib/path_velocity.h"

namespace cellplan::path {
namespace {

struct Phase {
  double t0 = 0, t1 = 0;
  Joints p0 = Joints::Zero(), v0 = Joints::Zero(), a = Joints::Zero();
  void Eval(double t, Joints* q, Joints* qd, Joints* qdd) const {
    const double tau = std::clamp(t - t0, 0.0, t1 - t0);
    *q = p0 + v0 * tau + 0.5 * a * tau * tau;
    *qd = v0 + a * tau;
    *qdd = a;
  }
  Joints End() const {
    Joints q, qd, qdd;
    Eval(t1, &q, &qd, &qdd);
    return q;
  }
};

// One rest-to-rest piece of the trajectory.
struct Chain {
  double duration = 0;
  std::vector<Phase> phases;                               // blended chain
  std::vector<motion::TrapezoidProfile> trapezoid;         // single segment
  Joints origin = Joints::Zero(), target = Joints::Zero();
  std::vector<std::pair<double, double>> blend_windows;    // for checking, per interior waypoint
  void Eval(double t, Joints* q, Joints* qd, Joints* qdd) const {
    if (t >= duration) {
      *q = target;
      qd->setZero();
      qdd->setZero();
      return;
    }
    if (!trapezoid.empty()) {
      for (int j = 0; j < kDof; ++j) {
        double p, v, a;
        trapezoid[j].Sample(t, &p, &v, &a);
        (*q)[j] = origin[j] + p;
        (*qd)[j] = v;
        (*qdd)[j] = a;
      }
      return;
    }
    auto it = std::upper_bound(phases.begin(), phases.end(), t,
                               [](double x, const Phase& p) { return x < p.t0; });
    const Phase& ph = it == phases.begin() ? phases.front() : *(it - 1);
    ph.Eval(t, q, qd, qdd);
  }
};

Chain Trapezoid(const PlanningSpace& space, const Joints& a, const Joints& b) {
  Chain c;
  c.origin = a;
  c.target = b;
  c.duration = motion::MoveTime(a, b, space.v_max, space.a_max);
  for (int j = 0; j < kDof; ++j) {
    c.trapezoid.push_back(motion::MakeSynchronisedProfile(b[j] - a[j], c.duration, space.v_max[j],
                                                          space.a_max[j]));
  }
  return c;
}

// LSPB through w[0..m] (m >= 2 segments), at rest at both ends.
bool Blended(const PlanningSpace& space, const std::vector<Joints>& w, Chain* out) {
  const int m = static_cast<int>(w.size()) - 1;
  const Joints& V = space.v_max;
  const Joints& A = space.a_max;
  std::vector<Joints> d(m);
  std::vector<double> T(m);
  for (int k = 0; k < m; ++k) {
    d[k] = w[k + 1] - w[k];
    T[k] = std::max(1e-4, (d[k].cwiseAbs().array() / V.array()).maxCoeff());
  }
  std::vector<Joints> v(m);
  std::vector<double> tb(m + 1, 0.0);  // tb[0]: start blend, tb[m]: end blend, others interior
  // End blend of an end segment of duration t covering |dist|: the shortest common blend time.
  auto end_blend = [&](const Joints& dist, double t, double* tb_out) {
    double need = 0;
    for (int j = 0; j < kDof; ++j) {
      const double disc = t * t - 2 * std::abs(dist[j]) / A[j];
      if (disc < 0) return false;
      need = std::max(need, t - std::sqrt(disc));
    }
    *tb_out = need;
    return true;
  };
  bool ok = false;
  for (int iter = 0; iter < 2000 && !ok; ++iter) {
    std::vector<double> grow(m, 1.0);
    // End segments.
    for (int side = 0; side < 2; ++side) {
      const int k = side == 0 ? 0 : m - 1;
      double& tbe = tb[side == 0 ? 0 : m];
      if (!end_blend(d[k], T[k], &tbe)) {
        double need = 0;
        for (int j = 0; j < kDof; ++j) need = std::max(need, std::sqrt(2 * std::abs(d[k][j]) / A[j]));
        grow[k] = std::max(grow[k], 1.0001 * need / T[k]);
        continue;
      }
      v[k] = d[k] / (T[k] - tbe / 2);
    }
    for (int k = 1; k < m - 1; ++k) v[k] = d[k] / T[k];
    bool fine = std::all_of(grow.begin(), grow.end(), [](double g) { return g == 1.0; });
    if (fine) {
      for (int k = 0; k < m; ++k) {
        const double r = (v[k].cwiseAbs().array() / V.array()).maxCoeff();
        if (r > 1 + 1e-9) grow[k] = std::max(grow[k], std::max(1.001, r));
      }
      for (int k = 1; k < m; ++k) {
        tb[k] = ((v[k] - v[k - 1]).cwiseAbs().array() / A.array()).maxCoeff();
      }
      for (int k = 0; k < m; ++k) {
        const double left = k == 0 ? tb[0] : tb[k] / 2;
        const double right = k == m - 1 ? tb[m] : tb[k + 1] / 2;
        if (left + right > T[k] * (1 + 1e-12)) {
          grow[k] = std::max(grow[k], std::clamp((left + right) / T[k], 1.001, 1.5));
        }
      }
    }
    ok = std::all_of(grow.begin(), grow.end(), [](double g) { return g == 1.0; });
    for (int k = 0; k < m; ++k) T[k] *= grow[k];
  }
  if (!ok) return false;

  // The growth above overshoots (growing a segment also shortens its blends). Shrink each segment
  // time by bisection while the whole chain stays feasible: a few rounds of coordinate descent.
  auto feasible = [&](const std::vector<double>& Tc, std::vector<Joints>* vc, std::vector<double>* tbc) {
    std::vector<Joints>& vv = *vc;
    std::vector<double>& bb = *tbc;
    for (int side = 0; side < 2; ++side) {
      const int k = side == 0 ? 0 : m - 1;
      double& tbe = bb[side == 0 ? 0 : m];
      if (!end_blend(d[k], Tc[k], &tbe)) return false;
      vv[k] = d[k] / (Tc[k] - tbe / 2);
    }
    for (int k = 1; k < m - 1; ++k) vv[k] = d[k] / Tc[k];
    for (int k = 0; k < m; ++k) {
      if ((vv[k].cwiseAbs().array() / V.array()).maxCoeff() > 1 + 1e-9) return false;
    }
    for (int k = 1; k < m; ++k) bb[k] = ((vv[k] - vv[k - 1]).cwiseAbs().array() / A.array()).maxCoeff();
    for (int k = 0; k < m; ++k) {
      const double left = k == 0 ? bb[0] : bb[k] / 2;
      const double right = k == m - 1 ? bb[m] : bb[k + 1] / 2;
      if (left + right > Tc[k] * (1 + 1e-12)) return false;
    }
    return true;
  };
  {
    std::vector<Joints> vc(m);
    std::vector<double> tbc(m + 1, 0.0);
    if (feasible(T, &vc, &tbc)) {
      for (int round = 0; round < 4; ++round) {
        for (int k = 0; k < m; ++k) {
          double hi = T[k], lo = 0.5 * T[k];
          for (int it = 0; it < 14; ++it) {
            std::vector<double> Tc = T;
            Tc[k] = 0.5 * (lo + hi);
            if (feasible(Tc, &vc, &tbc)) hi = Tc[k]; else lo = Tc[k];
          }
          T[k] = hi;
        }
      }
      feasible(T, &v, &tb);
    }
  }

  std::vector<double> tp(m + 1, 0.0);
  for (int k = 0; k < m; ++k) tp[k + 1] = tp[k] + T[k];
  Chain c;
  c.origin = w.front();
  c.target = w.back();
  c.duration = tp[m];
  auto add = [&](double t0, double t1, const Joints& p0, const Joints& v0, const Joints& a) {
    if (t1 > t0) c.phases.push_back({t0, t1, p0, v0, a});
  };
  add(0, tb[0], w[0], Joints::Zero(), tb[0] > 0 ? Joints(v[0] / tb[0]) : Joints::Zero());
  for (int k = 0; k < m; ++k) {
    const double l0 = k == 0 ? tb[0] : tp[k] + tb[k] / 2;
    const double l1 = k == m - 1 ? tp[m] - tb[m] : tp[k + 1] - tb[k + 1] / 2;
    // On the line through w[k] (passed at tp[k]); the start blend makes segment 0 start at tb0/2.
    const Joints p_l0 = k == 0 ? Joints(w[0] + v[0] * (l0 - tb[0] / 2)) : Joints(w[k] + v[k] * (l0 - tp[k]));
    add(l0, l1, p_l0, v[k], Joints::Zero());
    const Joints p_l1 = k == 0 ? Joints(w[0] + v[0] * (l1 - tb[0] / 2)) : Joints(w[k] + v[k] * (l1 - tp[k]));
    if (k < m - 1) {
      const double b0 = tp[k + 1] - tb[k + 1] / 2, b1 = tp[k + 1] + tb[k + 1] / 2;
      add(b0, b1, p_l1, v[k], tb[k + 1] > 0 ? Joints((v[k + 1] - v[k]) / tb[k + 1]) : Joints::Zero());
      c.blend_windows.push_back({b0, b1});
    } else {
      add(l1, tp[m], p_l1, v[k], tb[m] > 0 ? Joints(-v[k] / tb[m]) : Joints::Zero());
    }
  }
  *out = std::move(c);
  return true;
}

// Dense check of each blend's curve; returns the index (1..m-1 within the chain) of the first
// interior waypoint whose blend is not valid, or -1.
int FirstBadBlend(const PlanningSpace& space, const Chain& c, const TimingOptions& options,
                  int* states) {
  for (size_t b = 0; b < c.blend_windows.size(); ++b) {
    const auto [t0, t1] = c.blend_windows[b];
    Joints q0, qd, qdd, q1, qd1;
    c.Eval(t0, &q0, &qd, &qdd);
    c.Eval(t1, &q1, &qd1, &qdd);
    // Velocity is linear over a blend, so its largest joint speed is at one of the two ends.
    const double speed = std::max({1e-6, qd.cwiseAbs().maxCoeff(), qd1.cwiseAbs().maxCoeff()});
    const int n = std::max(2, static_cast<int>(std::ceil((t1 - t0) * speed / options.dense.max_joint_step)));
    std::vector<Joints> samples;
    for (int i = 0; i <= n; ++i) {
      Joints q;
      c.Eval(t0 + (t1 - t0) * i / n, &q, &qd, &qdd);
      samples.push_back(q);
    }
    const MotionCheck mc = CheckPath(space, samples, options.dense);
    *states += mc.states_checked;
    if (!mc.valid) return static_cast<int>(b) + 1;
  }
  return -1;
}

double ParabolicDuration(const PlanningSpace& space, const std::vector<Joints>& input) {
  std::vector<Joints> path;
  for (const Joints& q : input) {
    if (path.empty() || (q - path.back()).cwiseAbs().maxCoeff() > 1e-12) path.push_back(q);
  }
  if (path.size() < 2) return 0;
  if (path.size() == 2) return Trapezoid(space, path[0], path[1]).duration;
  Chain c;
  if (Blended(space, path, &c)) return c.duration;
  double t = 0;  // no blend found: rest at every waypoint
  for (size_t i = 0; i + 1 < path.size(); ++i) t += Trapezoid(space, path[i], path[i + 1]).duration;
  return t;
}

Trajectory ParabolicChains(const PlanningSpace& space, const std::vector<Joints>& input,
                           const TimingOptions& options) {
  Trajectory traj;
  std::vector<Joints> path;
  for (const Joints& q : input) {
    if (path.empty() || (q - path.back()).cwiseAbs().maxCoeff() > 1e-12) path.push_back(q);
  }
  if (path.empty()) return traj;
  if (path.size() == 1) {
    traj.points.push_back({0, path[0], Joints::Zero(), Joints::Zero()});
    return traj;
  }
  // stop[i]: the arm is at rest at waypoint i.
  std::vector<char> stop(path.size(), options.blend ? 0 : 1);
  stop.front() = stop.back() = 1;
  std::vector<Chain> chains;
  while (true) {
    chains.clear();
    bool retry = false;
    size_t i = 0;
    while (i + 1 < path.size()) {
      size_t j = i + 1;
      while (!stop[j]) ++j;
      Chain c;
      if (j == i + 1) {
        c = Trapezoid(space, path[i], path[j]);
      } else {
        std::vector<Joints> w(path.begin() + i, path.begin() + j + 1);
        if (!Blended(space, w, &c)) {
          for (size_t k = i + 1; k < j; ++k) stop[k] = 1;  // cannot happen in theory; stay safe
          retry = true;
          break;
        }
        if (options.check_blends && space.check) {
          const int bad = FirstBadBlend(space, c, options, &traj.blend_states_checked);
          if (bad > 0) {
            stop[i + bad] = 1;
            retry = true;
            break;
          }
        }
      }
      chains.push_back(std::move(c));
      i = j;
    }
    if (!retry) break;
  }
  for (size_t i = 1; i + 1 < path.size(); ++i) (stop[i] ? traj.stops : traj.blends)++;

  double t0 = 0;
  for (const Chain& c : chains) t0 += c.duration;
  traj.duration = t0;
  // Uniform samples over the whole trajectory, then the exact end.
  const int n = static_cast<int>(std::floor(traj.duration / options.sample_period + 1e-9));
  size_t ci = 0;
  double chain_start = 0;
  for (int s = 0; s <= n; ++s) {
    const double t = s * options.sample_period;
    while (ci + 1 < chains.size() && t >= chain_start + chains[ci].duration) {
      chain_start += chains[ci].duration;
      ++ci;
    }
    TimedPoint p;
    p.t = t;
    chains[ci].Eval(t - chain_start, &p.q, &p.qd, &p.qdd);
    if (s == 0) p.q = path.front();
    traj.points.push_back(p);
  }
  if (traj.points.back().t < traj.duration - 1e-9) {
    traj.points.push_back({traj.duration, path.back(), Joints::Zero(), Joints::Zero()});
  } else {
    traj.points.back().q = path.back();
    traj.points.back().qd.setZero();
    traj.points.back().qdd.setZero();
  }
  return traj;
}

// Time-optimal single straight move: a trapezoid in arc length under the tightest joint's limits,
// so the arm stays exactly on the segment that was checked.
struct StraightMove {
  Joints a, dir;
  motion::TrapezoidProfile s;
};

StraightMove Straight(const PlanningSpace& space, const Joints& a, const Joints& b) {
  StraightMove m;
  m.a = a;
  const double len = (b - a).norm();
  m.dir = (b - a) / len;
  double vs = std::numeric_limits<double>::infinity(), as = vs;
  for (int j = 0; j < kDof; ++j) {
    if (std::abs(m.dir[j]) < 1e-12) continue;
    vs = std::min(vs, space.v_max[j] / std::abs(m.dir[j]));
    as = std::min(as, space.a_max[j] / std::abs(m.dir[j]));
  }
  m.s = motion::MakeSynchronisedProfile(len, motion::JointMoveTime(len, vs, as), vs, as);
  return m;
}

std::vector<Joints> Dedup(const std::vector<Joints>& input) {
  std::vector<Joints> path;
  for (const Joints& q : input) {
    if (path.empty() || (q - path.back()).cwiseAbs().maxCoeff() > 1e-12) path.push_back(q);
  }
  return path;
}

// Uniform samples every `period` from t = 0, then the exact end at rest.
template <typename EvalFn>
void Sample(double duration, double period, const Joints& first, const Joints& last, EvalFn eval,
            Trajectory* traj) {
  traj->duration = duration;
  const int n = static_cast<int>(std::floor(duration / period + 1e-9));
  for (int k = 0; k <= n; ++k) {
    TimedPoint p;
    p.t = k * period;
    eval(p.t, &p);
    if (k == 0) {
      p.q = first;
      p.qd.setZero();
    }
    traj->points.push_back(p);
  }
  if (traj->points.back().t < duration - 1e-9) {
    traj->points.push_back({duration, last, Joints::Zero(), Joints::Zero()});
  } else {
    traj->points.back().q = last;
    traj->points.back().qd.setZero();
    traj->points.back().qdd.setZero();
  }
}

// Dense check of one blend arc: samples at most max_joint_step apart along it, the chords between
// them checked by CheckPath (the chord's distance to the arc is below 1e-5 rad at that spacing).
bool ArcValid(const PlanningSpace& space, const PathPiece& arc, const DenseCheckOptions& dense,
              int* states) {
  const int n = std::max(2, static_cast<int>(std::ceil(arc.length / dense.max_joint_step)));
  std::vector<Joints> samples(n + 1);
  for (int i = 0; i <= n; ++i) arc.Eval(arc.s0 + arc.length * i / n, &samples[i], nullptr, nullptr);
  const MotionCheck mc = CheckPath(space, samples, dense);
  *states += mc.states_checked;
  return mc.valid;
}

// The blended path after every arc has been checked: an arc that collides is retried with a
// quarter of its deviation, down to 1/64 of max_deviation, and then becomes a stop at its
// waypoint.
BlendedPath CheckedPath(const PlanningSpace& space, const std::vector<Joints>& path,
                        const TimingOptions& options, Trajectory* traj) {
  std::vector<double> dev(path.size(), options.blend ? options.max_deviation : 0.0);
  dev.front() = dev.back() = 0;
  const bool check = options.check_blends && static_cast<bool>(space.check);
  std::vector<char> checked(path.size(), 0);
  while (true) {
    BlendedPath bp(path, dev);
    if (!check) return bp;
    bool changed = false;
    for (size_t i = 1; i + 1 < path.size(); ++i) {
      const int arc = bp.ArcOfWaypoint(i);
      if (arc < 0 || checked[i]) continue;
      if (ArcValid(space, bp.Pieces()[arc], options.dense, &traj->blend_states_checked)) {
        checked[i] = 1;
        continue;
      }
      dev[i] = dev[i] < options.max_deviation / 50 ? 0.0 : dev[i] / 4;
      changed = true;
    }
    if (!changed) return bp;
  }
}

Trajectory TimeOptimal(const PlanningSpace& space, const std::vector<Joints>& path,
                       const TimingOptions& options) {
  Trajectory traj;
  if (path.size() == 2) {
    const StraightMove m = Straight(space, path[0], path[1]);
    Sample(m.s.duration, options.sample_period, path[0], path[1], [&](double t, TimedPoint* p) {
      double s, v, a;
      m.s.Sample(t, &s, &v, &a);
      p->q = m.a + m.dir * s;
      p->qd = m.dir * v;
      p->qdd = m.dir * a;
    }, &traj);
    return traj;
  }
  const BlendedPath bp = CheckedPath(space, path, options, &traj);
  traj.stops = static_cast<int>(bp.Stops().size());
  traj.blends = static_cast<int>(path.size()) - 2 - traj.stops;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const int arc = bp.ArcOfWaypoint(i);
    if (arc < 0) continue;
    const PathPiece& pc = bp.Pieces()[arc];
    Joints mid;
    pc.Eval(pc.s0 + pc.length / 2, &mid, nullptr, nullptr);
    traj.max_deviation = std::max(traj.max_deviation, (mid - path[i]).norm());
  }
  const SpeedProfile prof = TimeOptimalSpeed(bp, space.v_max, space.a_max, options.speed);
  const auto& pieces = bp.Pieces();
  Sample(prof.duration, options.sample_period, path.front(), path.back(), [&](double t, TimedPoint* p) {
    double s, sd, sdd;
    size_t i;
    prof.At(t, &s, &sd, &sdd, &i);
    Joints dq, ddq;
    pieces[prof.piece[i]].Eval(s, &p->q, &dq, &ddq);
    p->qd = dq * sd;
    p->qdd = dq * sdd + ddq * (sd * sd);
  }, &traj);
  return traj;
}

}  // namespace

double BlendedDuration(const PlanningSpace& space, const std::vector<Joints>& input,
                       const TimingOptions& options) {
  if (options.method == TimingMethod::kParabolicBlends) return ParabolicDuration(space, input);
  const std::vector<Joints> path = Dedup(input);
  if (path.size() < 2) return 0;
  if (path.size() == 2) return Straight(space, path[0], path[1]).s.duration;
  std::vector<double> dev(path.size(), options.blend ? options.max_deviation : 0.0);
  return TimeOptimalSpeed(BlendedPath(path, dev), space.v_max, space.a_max, options.speed).duration;
}

Trajectory TimeParameterize(const PlanningSpace& space, const std::vector<Joints>& input,
                            const TimingOptions& options) {
  if (options.method == TimingMethod::kParabolicBlends) return ParabolicChains(space, input, options);
  const std::vector<Joints> path = Dedup(input);
  Trajectory traj;
  if (path.empty()) return traj;
  if (path.size() == 1) {
    traj.points.push_back({0, path[0], Joints::Zero(), Joints::Zero()});
    return traj;
  }
  return TimeOptimal(space, path, options);
}

}  // namespace cellplan::path
