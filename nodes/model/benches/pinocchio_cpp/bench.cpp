// Pinocchio C++ timing of the same calls as benches/dynamics.rs (LWR 4+, same state), best of 200
// batches of 1000 calls, and the median of the batches. The model is the URDF as parsed by Pinocchio's
// Python bindings, written as plain text (joint parent, placement, body inertia; the pip package ships no
// urdfdom headers) and rebuilt here joint by joint with the same joint types. Built and run by
// tests/python/model_pinocchio_cpp_timing.py against the Pinocchio of the venv (pip package `pin`).
#include <pinocchio/fwd.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

template <class F> static void timeit(const char *name, F f) {
  std::vector<double> t;
  double sink = 0;
  for (int b = 0; b < 200; ++b) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 1000; ++i) sink += f();
    auto t1 = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / 1000.0);
  }
  std::sort(t.begin(), t.end());
  std::printf("%-34s best %8.1f ns   median %8.1f ns   (%g)\n", name, t[0], t[t.size() / 2], sink * 0.0);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench MODEL.txt (written by tests/python/model_pinocchio_cpp_timing.py)\n");
    return 2;
  }
  pinocchio::Model model;
  std::ifstream in(argv[1]);
  int njoints = 0;
  in >> njoints;
  for (int k = 0; k < njoints; ++k) {
    std::string name, type;
    int parent;
    double r[9], p[3], m, c[3], I[6], ax[3];
    in >> name >> type >> parent;
    for (double &x : r) in >> x;
    for (double &x : p) in >> x;
    for (double &x : ax) in >> x;
    in >> m;
    for (double &x : c) in >> x;
    for (double &x : I) in >> x;
    Eigen::Matrix3d R;
    R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    pinocchio::SE3 M(R, Eigen::Vector3d(p[0], p[1], p[2]));
    pinocchio::JointIndex id;
    if (type == "JointModelRZ")
      id = model.addJoint(parent, pinocchio::JointModelRZ(), M, name);
    else
      id = model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(ax[0], ax[1], ax[2]), M, name);
    Eigen::Matrix3d In;
    In << I[0], I[1], I[2], I[1], I[3], I[4], I[2], I[4], I[5];
    model.appendBodyToJoint(id, pinocchio::Inertia(m, Eigen::Vector3d(c[0], c[1], c[2]), In));
  }
  {
    std::string name;
    int parent;
    double r[9], p[3];
    in >> name >> parent;
    for (double &x : r) in >> x;
    for (double &x : p) in >> x;
    Eigen::Matrix3d R;
    R << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    model.addFrame(pinocchio::Frame(name, parent, 0, pinocchio::SE3(R, Eigen::Vector3d(p[0], p[1], p[2])),
                                    pinocchio::OP_FRAME));
  }
  if (!in) {
    std::fprintf(stderr, "bench: cannot read model file %s\n", argv[1]);
    return 1;
  }
  pinocchio::Data data(model);
  Eigen::VectorXd q(7), v(7), a(7);
  q << 0.3, -0.7, 1.1, 1.4, -0.5, 0.9, -1.2;
  v << 0.5, -0.2, 0.8, -1.0, 0.3, 0.6, -0.4;
  a << 1.0, 0.4, -0.3, 0.2, -0.9, 0.5, 0.7;
  const auto ee = model.getFrameId("lwr_ee");
  pinocchio::Data::Matrix6x J(6, model.nv);
  {
    const Eigen::VectorXd tau = pinocchio::rnea(model, data, q, v, a);
    std::printf("check rnea:");
    for (int i = 0; i < tau.size(); ++i) std::printf(" %.17g", tau[i]);
    std::printf("\n");
  }
  timeit("dynamics/rnea_lwr4plus", [&] { return pinocchio::rnea(model, data, q, v, a)[0]; });
  timeit("dynamics/crba_lwr4plus", [&] { return pinocchio::crba(model, data, q)(0, 0); });
  timeit("dynamics/aba_lwr4plus", [&] { return pinocchio::aba(model, data, q, v, a)[0]; });
  timeit("kinematics/fk_jacobian_lwr4plus", [&] {
    J.setZero();
    pinocchio::computeFrameJacobian(model, data, q, ee, pinocchio::LOCAL_WORLD_ALIGNED, J);
    return J(0, 0);
  });
  return 0;
}
