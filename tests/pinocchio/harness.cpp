// Pinocchio side of the side-by-side benchmark (tests/pinocchio/run.sh builds and runs it).
//
//   pin_bench values MODEL STATES OUT   write every quantity for every state to OUT (text)
//   pin_bench time   MODEL STATES MS    time each quantity for about MS ms, print "time NAME ns"
//
// MODEL and STATES are the files prepare.py writes from Pinocchio's own URDF parser (Python):
// the model as joint types, placements and inertias, and "n K" then K lines of q, q̇, q̈.
// One process is one timing round; run.sh interleaves rounds with the generated code's and keeps
// the minimum per quantity, so a noisy neighbour slows a round instead of skewing the ratio.
//
// Why the model is rebuilt here rather than parsed with pinocchio::urdf::buildModel: a Model
// built by the wheel's libpinocchio_parsers.so and used by code compiled with -march=native
// crashes (Eigen's static alignment is 16 bytes in the wheel, 64 with AVX-512), so the model must
// be built by the code that uses it. compare.py checks the rebuilt model against Pinocchio's
// Python bindings on the URDF (M, τ to 1e-12).
//
// Built twice by run.sh: `pin_native` instantiates the algorithms in this translation unit with
// -O3 -march=native (the fastest Pinocchio a C++ user can get); `pin_so` is compiled without
// -march=native (the wheel's ABI) and with PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION, so the
// double-precision algorithms run from the wheel's precompiled libpinocchio_default.so.
#include <pinocchio/algorithm/cholesky.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

using Model = pinocchio::Model;
using Data = pinocchio::Data;
using Vec = Eigen::VectorXd;
using Mat = Eigen::MatrixXd;

namespace {

// One line per joint, in Pinocchio's order: "joint NAME PARENT TYPE axis(3) R(9, row-major) p(3)
// mass lever(3) I_c(9, row-major) armature"; and "gravity gx gy gz".
Model load_model(const std::string &path) {
  std::ifstream in(path);
  Model model;
  std::string tag;
  auto read = [&](auto &m) {
    for (int i = 0; i < m.rows(); ++i)
      for (int j = 0; j < m.cols(); ++j) in >> m(i, j);
  };
  while (in >> tag) {
    if (tag == "gravity") {
      Eigen::Vector3d g;
      read(g);
      model.gravity.linear(g);
      continue;
    }
    if (tag != "joint") break;
    std::string name, type;
    int parent = 0;
    Eigen::Vector3d axis, p, lever;
    Eigen::Matrix3d r, inertia;
    double mass = 0, armature = 0;
    in >> name >> parent >> type;
    read(axis);
    read(r);
    read(p);
    in >> mass;
    read(lever);
    read(inertia);
    in >> armature;
    const pinocchio::SE3 placement(r, p);
    pinocchio::JointIndex id = 0;
    // The joint types Pinocchio's URDF parser chose, so both run the same specialised joints.
    if (type == "RX") id = model.addJoint(parent, pinocchio::JointModelRX(), placement, name);
    else if (type == "RY") id = model.addJoint(parent, pinocchio::JointModelRY(), placement, name);
    else if (type == "RZ") id = model.addJoint(parent, pinocchio::JointModelRZ(), placement, name);
    else if (type == "PX") id = model.addJoint(parent, pinocchio::JointModelPX(), placement, name);
    else if (type == "PY") id = model.addJoint(parent, pinocchio::JointModelPY(), placement, name);
    else if (type == "PZ") id = model.addJoint(parent, pinocchio::JointModelPZ(), placement, name);
    else if (type == "RU")
      id = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(axis), placement, name);
    else if (type == "PU")
      id = model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(axis), placement, name);
    else {
      std::cerr << "pin_bench: " << path << ": joint type " << type << " not supported\n";
      std::exit(2);
    }
    model.appendBodyToJoint(id, pinocchio::Inertia(mass, lever, inertia), pinocchio::SE3::Identity());
    model.armature[model.idx_vs[id]] = armature;
  }
  if (!in.eof() || model.nv == 0) {
    std::cerr << "pin_bench: " << path << " is not a model file\n";
    std::exit(2);
  }
  return model;
}

struct State {
  Vec q, qd, qdd;
};

std::vector<State> read_states(const std::string &path, int nv) {
  std::ifstream in(path);
  int n = 0, k = 0;
  if (!(in >> n >> k) || n != nv || k <= 0) {
    std::cerr << "pin_bench: " << path << " has " << n << " coordinates, the model " << nv << "\n";
    std::exit(2);
  }
  std::vector<State> states(k);
  for (auto &s : states) {
    s.q.resize(n);
    s.qd.resize(n);
    s.qdd.resize(n);
    for (int i = 0; i < n; ++i) in >> s.q[i];
    for (int i = 0; i < n; ++i) in >> s.qd[i];
    for (int i = 0; i < n; ++i) in >> s.qdd[i];
  }
  if (!in) {
    std::cerr << "pin_bench: " << path << " is truncated\n";
    std::exit(2);
  }
  return states;
}

// Keeps the compiler from dropping a result it can see is unused (google-benchmark's trick).
template <class T> inline void sink(T &value) { asm volatile("" : : "r,m"(value) : "memory"); }

void symmetrize(Mat &m) {
  m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
}

void write_row(std::ostream &out, const char *name, int k, const Mat &m) {
  out << name << ' ' << k;
  for (int i = 0; i < m.rows(); ++i)  // row-major, as the Rust side writes it
    for (int j = 0; j < m.cols(); ++j) out << ' ' << m(i, j);
  out << '\n';
}

void values(const Model &model, const Model &model_nog, const std::vector<State> &states,
            const std::string &path) {
  Data data(model), data_nog(model_nog);
  std::ofstream out(path);
  out.precision(17);
  out << "joints";
  for (pinocchio::JointIndex j = 1; j < (pinocchio::JointIndex)model.njoints; ++j)
    out << ' ' << model.names[j];
  out << '\n';
  const Vec zero = Vec::Zero(model.nv);
  const double h = 1e-6;  // central difference step for Ṁ along q̇ (an independent check only)
  for (int k = 0; k < (int)states.size(); ++k) {
    const State &s = states[k];
    Mat m = pinocchio::crba(model, data, s.q);
    symmetrize(m);
    write_row(out, "M", k, m);
    pinocchio::cholesky::decompose(model, data);  // reads data.M (upper triangle) from crba
    write_row(out, "U", k, data.U);
    write_row(out, "D", k, data.D.transpose());
    write_row(out, "tau", k, pinocchio::rnea(model, data, s.q, s.qd, s.qdd).transpose());
    write_row(out, "C", k, pinocchio::computeCoriolisMatrix(model, data, s.q, s.qd));
    write_row(out, "Cqd", k, pinocchio::rnea(model_nog, data_nog, s.q, s.qd, zero).transpose());
    write_row(out, "G", k, pinocchio::computeGeneralizedGravity(model, data, s.q).transpose());
    // τ = Y(q, q̇, q̈) π, π per joint in toDynamicParameters' order (about the joint frame).
    write_row(out, "Y", k, pinocchio::computeJointTorqueRegressor(model, data, s.q, s.qd, s.qdd));
    Mat mp = pinocchio::crba(model, data, Vec(s.q + h * s.qd));
    symmetrize(mp);
    Mat mm = pinocchio::crba(model, data, Vec(s.q - h * s.qd));
    symmetrize(mm);
    write_row(out, "Mdot_fd", k, (mp - mm) / (2 * h));
  }
}

// CPU time of this thread in ms: on a shared machine, time spent descheduled is not counted.
double thread_ms() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (double)t.tv_sec * 1e3 + (double)t.tv_nsec * 1e-6;
}

// Calls f(state index) over all states until about `ms` milliseconds of CPU time have passed;
// ns per call. The same loop as bench.rs's `time_it`.
template <class F> double time_it(int nstates, double ms, F &&f) {
  for (int i = 0; i < nstates; ++i) f(i);  // warm-up
  long calls = 0;
  const double start = thread_ms();
  double elapsed = 0;
  do {
    for (int i = 0; i < nstates; ++i) f(i);
    calls += nstates;
    elapsed = thread_ms() - start;
  } while (elapsed < ms);
  return elapsed * 1e6 / (double)calls;
}

void timing(const Model &model, const Model &model_nog, const std::vector<State> &states,
            double ms) {
  Data data(model), data_nog(model_nog);
  const int n = (int)states.size();
  const Vec zero = Vec::Zero(model.nv);
  // cholesky::decompose factors data.M in place of nothing (it writes U, D, Dinv): one Data per
  // state with M already computed, so the timed loop is the factorization alone, no copy of M.
  std::vector<Data> factored(n, Data(model));
  for (int i = 0; i < n; ++i) pinocchio::crba(model, factored[i], states[i].q);

  auto report = [](const char *name, double ns) { std::printf("time %s %.3f\n", name, ns); };
  report("M", time_it(n, ms, [&](int i) { sink(pinocchio::crba(model, data, states[i].q)); }));
  report("M_sym", time_it(n, ms, [&](int i) {
           pinocchio::crba(model, data, states[i].q);
           symmetrize(data.M);
           sink(data.M);
         }));
  report("tau", time_it(n, ms, [&](int i) {
           const State &s = states[i];
           sink(pinocchio::rnea(model, data, s.q, s.qd, s.qdd));
         }));
  report("C", time_it(n, ms, [&](int i) {
           sink(pinocchio::computeCoriolisMatrix(model, data, states[i].q, states[i].qd));
         }));
  report("Cqd", time_it(n, ms, [&](int i) {
           sink(pinocchio::rnea(model_nog, data_nog, states[i].q, states[i].qd, zero));
         }));
  report("G", time_it(n, ms, [&](int i) {
           sink(pinocchio::computeGeneralizedGravity(model, data, states[i].q));
         }));
  report("Y", time_it(n, ms, [&](int i) {
           const State &s = states[i];
           sink(pinocchio::computeJointTorqueRegressor(model, data, s.q, s.qd, s.qdd));
         }));
  report("LDLT", time_it(n, ms, [&](int i) {
           sink(pinocchio::cholesky::decompose(model, factored[i]));
         }));
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 5) {
    std::cerr << "usage: pin_bench values MODEL STATES OUT | pin_bench time MODEL STATES MS\n";
    return 2;
  }
  const std::string cmd = argv[1];
  const Model model = load_model(argv[2]);  // fixed base: no root joint
  // C q̇ is timed as rnea(q, q̇, 0) on a copy of the model without gravity: one recursion, the
  // cheapest way Pinocchio offers (nonLinearEffects − computeGeneralizedGravity would be two).
  Model model_nog = model;
  model_nog.gravity.setZero();
  const auto states = read_states(argv[3], model.nv);
  if (cmd == "values") {
    values(model, model_nog, states, argv[4]);
  } else if (cmd == "time") {
    timing(model, model_nog, states, std::atof(argv[4]));
  } else {
    std::cerr << "pin_bench: unknown command " << cmd << "\n";
    return 2;
  }
  return 0;
}
