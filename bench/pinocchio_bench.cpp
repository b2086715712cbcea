// Reference timings of Pinocchio's RNEA, CRBA and ABA on a URDF, for comparing
// against `oaca bench dynamics --urdf FILE` (see bench/compare.sh, which also
// builds this file against the pip wheel's libpinocchio).
//
//   pinocchio_bench URDF [--calls 100000] [--rounds 5] [--states 256] [--seed 42]
//
// Method (the same as oaca's): draw --states random states (fixed seed):
// q ~ U[lower, upper] position limits (a non-finite limit is clipped to +-pi, a
// degenerate range upper <= lower becomes [-pi, pi]), v ~ U[-2, 2],
// a ~ U[-5, 5], tau ~ U[-10, 10]. For each op, one warm-up round and then
// --rounds rounds of --calls calls cycling over the states; the time per call
// of each round is wall time / calls, and the reported figure is the median of
// the rounds, in microseconds.
//
//   rnea: pinocchio::rnea(model, data, q, v, a)
//   crba: pinocchio::crba(model, data, q) followed by copying the upper
//         triangle into the strictly lower one, INCLUDED in the timing (oaca
//         returns the full symmetric matrix; Pinocchio fills only the upper
//         triangle)
//   aba:  pinocchio::aba(model, data, q, v, tau)
//
// Both the LOCAL (Pinocchio's default) and WORLD conventions are timed for
// CRBA and ABA; crba_us / aba_us are the faster of the two (Pinocchio at its
// best), and the per-convention figures are printed as extra keys.
//
// Before timing, the results are checked for self-consistency
// (M(q) * aba(q, v, tau) + nle(q, v) == tau and rnea == M a + nle), so a
// broken build (e.g. an Eigen ABI mismatch) fails loudly instead of timing
// garbage.
//
// The last stdout line is one JSON object:
//   {"rnea_us":..., "crba_us":..., "aba_us":..., ...}

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <vector>

namespace pin = pinocchio;
using Eigen::VectorXd;

namespace {

struct State {
  VectorXd q, v, a, tau;
};

volatile double g_sink = 0.0;

template <typename F>
double time_op(F&& f, std::size_t n_states, long calls, int rounds) {
  std::vector<double> per_call;
  for (int r = -1; r < rounds; ++r) {  // r == -1: warm-up
    double acc = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    std::size_t i = 0;
    for (long c = 0; c < calls; ++c) {
      acc += f(i);
      if (++i == n_states) i = 0;
    }
    auto t1 = std::chrono::steady_clock::now();
    g_sink = g_sink + acc;
    if (r >= 0)
      per_call.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / calls);
  }
  std::sort(per_call.begin(), per_call.end());
  std::size_t m = per_call.size();
  return m % 2 ? per_call[m / 2] : 0.5 * (per_call[m / 2 - 1] + per_call[m / 2]);
}

[[noreturn]] void usage(const char* argv0) {
  std::fprintf(stderr,
               "usage: %s URDF [--calls N] [--rounds N] [--states N] [--seed N]\n", argv0);
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string urdf;
  long calls = 100000;
  int rounds = 5;
  int n_states = 256;
  unsigned long seed = 42;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> const char* {
      if (i + 1 >= argc) usage(argv[0]);
      return argv[++i];
    };
    if (a == "--calls") calls = std::atol(next());
    else if (a == "--rounds") rounds = std::atoi(next());
    else if (a == "--states") n_states = std::atoi(next());
    else if (a == "--seed") seed = std::strtoul(next(), nullptr, 10);
    else if (a == "-h" || a == "--help") usage(argv[0]);
    else if (!a.empty() && a[0] == '-') usage(argv[0]);
    else urdf = a;
  }
  if (urdf.empty() || calls <= 0 || rounds <= 0 || n_states <= 0) usage(argv[0]);

  pin::Model model;
  try {
    pin::urdf::buildModel(urdf, model);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pinocchio_bench: cannot load %s: %s\n", urdf.c_str(), e.what());
    return 2;
  }
  if (model.nq != model.nv) {
    std::fprintf(stderr, "pinocchio_bench: nq != nv (continuous/free joints) not supported\n");
    return 2;
  }
  pin::Data data(model);
  const int nv = model.nv;

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  std::vector<State> states(n_states);
  for (auto& s : states) {
    s.q.resize(nv); s.v.resize(nv); s.a.resize(nv); s.tau.resize(nv);
    for (int j = 0; j < nv; ++j) {
      double lo = model.lowerPositionLimit[j], hi = model.upperPositionLimit[j];
      if (!std::isfinite(lo)) lo = -M_PI;
      if (!std::isfinite(hi)) hi = M_PI;
      if (hi <= lo) { lo = -M_PI; hi = M_PI; }
      s.q[j] = uni(lo, hi);
    }
    for (int j = 0; j < nv; ++j) s.v[j] = uni(-2.0, 2.0);
    for (int j = 0; j < nv; ++j) s.a[j] = uni(-5.0, 5.0);
    for (int j = 0; j < nv; ++j) s.tau[j] = uni(-10.0, 10.0);
  }

  auto fill_lower = [&]() {
    data.M.triangularView<Eigen::StrictlyLower>() =
        data.M.transpose().triangularView<Eigen::StrictlyLower>();
  };

  // Self-consistency check of the build.
  {
    double worst = 0.0;
    for (int k = 0; k < std::min(n_states, 16); ++k) {
      const State& s = states[k];
      for (auto conv : {pin::Convention::LOCAL, pin::Convention::WORLD}) {
        pin::crba(model, data, s.q, conv);
        fill_lower();
        Eigen::MatrixXd M = data.M;
        VectorXd nle = pin::rnea(model, data, s.q, s.v, VectorXd::Zero(nv));
        VectorXd tau = pin::rnea(model, data, s.q, s.v, s.a);
        VectorXd qdd = pin::aba(model, data, s.q, s.v, s.tau, conv);
        VectorXd r1 = M * qdd + nle - s.tau;
        VectorXd r2 = M * s.a + nle - tau;
        double scale = 1.0 + s.tau.cwiseAbs().maxCoeff() + tau.cwiseAbs().maxCoeff();
        worst = std::max(worst, std::max(r1.cwiseAbs().maxCoeff(), r2.cwiseAbs().maxCoeff()) / scale);
      }
    }
    if (!(worst < 1e-8)) {
      std::fprintf(stderr, "pinocchio_bench: self-check failed (residual %g): broken build?\n", worst);
      return 3;
    }
  }

  const std::size_t ns = states.size();
  double rnea_us = time_op([&](std::size_t i) {
    const State& s = states[i];
    return pin::rnea(model, data, s.q, s.v, s.a)[0];
  }, ns, calls, rounds);
  double crba_local_us = time_op([&](std::size_t i) {
    pin::crba(model, data, states[i].q, pin::Convention::LOCAL);
    fill_lower();
    return data.M(nv - 1, 0);
  }, ns, calls, rounds);
  double crba_world_us = time_op([&](std::size_t i) {
    pin::crba(model, data, states[i].q, pin::Convention::WORLD);
    fill_lower();
    return data.M(nv - 1, 0);
  }, ns, calls, rounds);
  double aba_local_us = time_op([&](std::size_t i) {
    const State& s = states[i];
    return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::LOCAL)[0];
  }, ns, calls, rounds);
  double aba_world_us = time_op([&](std::size_t i) {
    const State& s = states[i];
    return pin::aba(model, data, s.q, s.v, s.tau, pin::Convention::WORLD)[0];
  }, ns, calls, rounds);

#ifdef PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION
  const char* variant = "prebuilt";  // algorithms run from the wheel's libpinocchio_default.so
#else
  const char* variant = "header";    // algorithms instantiated in this file with its flags
#endif
  std::printf(
      "{\"rnea_us\":%.6g,\"crba_us\":%.6g,\"aba_us\":%.6g,"
      "\"crba_local_us\":%.6g,\"crba_world_us\":%.6g,\"aba_local_us\":%.6g,\"aba_world_us\":%.6g,"
      "\"nv\":%d,\"calls\":%ld,\"rounds\":%d,\"states\":%d,\"variant\":\"%s\","
      "\"crba_includes_lower_fill\":true,\"pinocchio\":\"%s\"}\n",
      rnea_us, std::min(crba_local_us, crba_world_us), std::min(aba_local_us, aba_world_us),
      crba_local_us, crba_world_us, aba_local_us, aba_world_us, nv, calls, rounds, n_states,
      variant, PINOCCHIO_VERSION);
  return 0;
}
