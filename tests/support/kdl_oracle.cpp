#include "kdl_oracle.h"

#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <stdexcept>

namespace hrisim::testing {

struct KdlOracle::Impl {
  KDL::Chain chain;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac;
  std::unique_ptr<KDL::ChainJntToJacDotSolver> jac_dot;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  KDL::JntArray q{control::kDof}, dq{control::kDof}, out{control::kDof};
  KDL::JntSpaceInertiaMatrix mass{control::kDof};
  KDL::Jacobian jacobian{control::kDof};
  KDL::Frame frame;
};

namespace {
void Load(KDL::JntArray& target, const control::Vector7& v) { target.data = v; }
}  // namespace

KdlOracle::KdlOracle(const std::string& urdf_path, const std::string& base, const std::string& tip)
    : impl_(std::make_unique<Impl>()) {
  KDL::Tree tree;
  if (!kdl_parser::treeFromFile(urdf_path, tree)) {
    throw std::runtime_error("kdl_parser could not read " + urdf_path);
  }
  if (!tree.getChain(base, tip, impl_->chain)) {
    throw std::runtime_error("KDL tree has no chain " + base + " -> " + tip);
  }
  impl_->fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(impl_->chain);
  impl_->jac = std::make_unique<KDL::ChainJntToJacSolver>(impl_->chain);
  impl_->jac_dot = std::make_unique<KDL::ChainJntToJacDotSolver>(impl_->chain);
  impl_->dyn = std::make_unique<KDL::ChainDynParam>(impl_->chain, KDL::Vector(0.0, 0.0, -9.81));
}

KdlOracle::~KdlOracle() = default;

int KdlOracle::joint_count() const { return static_cast<int>(impl_->chain.getNrOfJoints()); }

void KdlOracle::ForwardKinematics(const control::Vector7& q, Eigen::Vector3d& position,
                                  Eigen::Matrix3d& rotation) {
  Load(impl_->q, q);
  impl_->fk->JntToCart(impl_->q, impl_->frame);
  for (int r = 0; r < 3; ++r) {
    position[r] = impl_->frame.p(r);
    for (int c = 0; c < 3; ++c) rotation(r, c) = impl_->frame.M(r, c);
  }
}

control::Matrix6x7 KdlOracle::Jacobian(const control::Vector7& q) {
  Load(impl_->q, q);
  impl_->jac->JntToJac(impl_->q, impl_->jacobian);
  return impl_->jacobian.data;
}

control::Matrix6x7 KdlOracle::JacobianDot(const control::Vector7& q, const control::Vector7& dq) {
  KDL::JntArrayVel state(control::kDof);
  state.q.data = q;
  state.qdot.data = dq;
  impl_->jac_dot->JntToJacDot(state, impl_->jacobian);
  return impl_->jacobian.data;
}

control::Matrix7 KdlOracle::MassMatrix(const control::Vector7& q) {
  Load(impl_->q, q);
  impl_->dyn->JntToMass(impl_->q, impl_->mass);
  return impl_->mass.data;
}

control::Vector7 KdlOracle::CoriolisTorque(const control::Vector7& q, const control::Vector7& dq) {
  Load(impl_->q, q);
  Load(impl_->dq, dq);
  impl_->dyn->JntToCoriolis(impl_->q, impl_->dq, impl_->out);
  return impl_->out.data;
}

control::Vector7 KdlOracle::Gravity(const control::Vector7& q) {
  Load(impl_->q, q);
  impl_->dyn->JntToGravity(impl_->q, impl_->out);
  return impl_->out.data;
}

}  // namespace hrisim::testing
