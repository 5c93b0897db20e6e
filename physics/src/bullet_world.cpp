// BulletWorld: the URDF arm as a fixed-base btMultiBody, built by hand (Debian packages no URDF
// importer) from one RobotDescription: the joint chain and the merged inertias (tool folded into
// link 7) from the RobotModel built from it, the colliders from its collision geometry (mesh
// files through hrisim_mesh). Each Bullet link frame sits at the link's centre of mass on its
// principal axes (setupRevolute wants a diagonal inertia).
#include "hrisim/physics/bullet_world.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "block_pool.h"
#include "hrisim/control/robot_description.h"
#include "hrisim/mesh/mesh_file.h"

static_assert(sizeof(btScalar) == 8, "hrisim_physics needs Bullet built with double precision");

namespace hrisim::physics {
namespace {

using control::kDof;
using control::Vector7;

constexpr double kShapeMargin = 0.001;  // m; Bullet's 0.04 default is wider than the tool itself

btVector3 ToBt(const Eigen::Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }
Eigen::Vector3d ToEigen(const btVector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); }

btQuaternion ToBt(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

btTransform ToBt(const Eigen::Isometry3d& t) {
  return btTransform(ToBt(Eigen::Matrix3d(t.linear())), ToBt(Eigen::Vector3d(t.translation())));
}

Eigen::Isometry3d ToEigen(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() = ToEigen(t.getOrigin());
  return out;
}

// The vertices of every mesh in a file (node transforms applied), scaled; throws when unreadable.
std::vector<Eigen::Vector3d> LoadMeshVertices(const std::string& path, const Eigen::Vector3d& scale,
                                              const std::string& what) {
  mesh::MeshFile file;
  std::string error;
  if (!mesh::LoadMeshFile(path, scale, file, &error)) throw std::runtime_error(what + ": " + error);
  if (file.vertices.size() < 4) {
    throw std::runtime_error(what + ": mesh file '" + path + "' has fewer than 4 vertices");
  }
  return std::move(file.vertices);
}

// A convex hull through `vertices`.
btConvexHullShape* HullShape(const std::vector<Eigen::Vector3d>& vertices) {
  auto* hull = new btConvexHullShape();
  for (const auto& v : vertices) hull->addPoint(ToBt(v), false);
  hull->recalcLocalAabb();
  hull->optimizeConvexHull();
  return hull;
}

// Principal frame of a rigid body: rotation (columns = principal axes, det +1) and the moments.
struct PrincipalFrame {
  Eigen::Isometry3d link_to_principal = Eigen::Isometry3d::Identity();  // pose of P in L
  Eigen::Vector3d moments = Eigen::Vector3d::Zero();
};

PrincipalFrame Diagonalise(const control::RigidBodyInertia& body) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(body.inertia_com);
  if (solver.info() != Eigen::Success) throw std::runtime_error("inertia cannot be diagonalised");
  Eigen::Matrix3d r = solver.eigenvectors();
  if (r.determinant() < 0.0) r.col(2) = -r.col(2);
  PrincipalFrame frame;
  frame.link_to_principal.linear() = r;
  frame.link_to_principal.translation() = body.com;
  frame.moments = solver.eigenvalues();
  return frame;
}

}  // namespace

struct BulletWorld::Impl {
  // One robot body (base or link) for contact reporting.
  struct BodyInfo {
    std::string name;
    std::vector<bool> child_is_tool;  // per compound child: shape came from a fixed descendant
  };

  // Bullet's allocations come from the block pool (installed before the world's first one): a
  // step that meets a new pair of bounding boxes calls no malloc.
  bool pool;
  WorldOptions options;
  std::shared_ptr<const control::RobotDescription> robot;
  control::RobotModel model;
  control::ModelData data;  // our model at q (the start state of the next step)
  // The links Bullet carries: the model's with each rotor folded into its link. In the geared
  // form each step adds the joint torque that makes this tree follow the geared dynamics.
  control::RobotModel tree_model;
  control::ModelData tree_data;
  bool geared = false;

  std::unique_ptr<btDefaultCollisionConfiguration> config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::unique_ptr<btMultiBody> body;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> link_colliders;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::vector<std::string> static_names;
  std::vector<std::unique_ptr<btMultiBodyJointLimitConstraint>> stops;
  bool fk_valid = false;  // data's frames are those of q
  // B^-1 for the joint friction solve, and the q it was computed at.
  control::Matrix7 inverse_inertia = control::Matrix7::Identity();
  control::Vector7 inverse_inertia_q = control::Vector7::Constant(1e9);
  std::array<BodyInfo, kDof + 1> bodies;  // [0] base, [i + 1] link i

  std::array<Eigen::Isometry3d, kDof> principal_to_link;  // pose of L in P, per link
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;

  Vector7 tau = Vector7::Zero();
  struct Wrench {
    int link;
    Eigen::Vector3d point, force, torque;
  };
  std::vector<Wrench> wrenches;
  double time = 0.0;
  Vector7 q = Vector7::Zero(), dq = Vector7::Zero(), tau_ext = Vector7::Zero();
  std::vector<Contact> contacts;
  bool tool_contact = false;

  explicit Impl(const WorldOptions& opts)
      : pool((detail::InstallBulletBlockPool(), true)),
        options(opts),
        robot(opts.robot ? opts.robot : ReadDescription(opts.urdf_path)),
        model(LoadModel(*robot, opts.drive_inertia_scale, opts.drive_model)),
        tree_model(model.WithDriveModel(control::DriveModel::kFolded)),
        geared(opts.drive_model == control::DriveModel::kGeared &&
               model.drive_inertias().maxCoeff() > 0.0) {}

  ~Impl() {
    if (!world) return;
    for (auto& m : stops) world->removeMultiBodyConstraint(m.get());
    for (auto& c : link_colliders) world->removeCollisionObject(c.get());
    for (auto& s : statics) world->removeCollisionObject(s.get());
    if (body) world->removeMultiBody(body.get());
  }

  static std::shared_ptr<const control::RobotDescription> ReadDescription(const std::string& path) {
    try {
      return std::make_shared<const control::RobotDescription>(
          control::RobotDescription::FromUrdfFile(path));
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("BulletWorld: ") + e.what());
    }
  }

  static control::RobotModel LoadModel(const control::RobotDescription& robot,
                                       double drive_inertia_scale,
                                       control::DriveModel drive_model) {
    try {
      return control::RobotModel::FromDescription(robot)
          .WithDriveInertiaScale(drive_inertia_scale)
          .WithDriveModel(drive_model);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("BulletWorld: ") + e.what());
    }
  }

  btCollisionShape* Own(btCollisionShape* shape) {
    shapes.emplace_back(shape);
    return shape;
  }

  // A convex Bullet shape for a collision geometry of link `link_name`.
  btCollisionShape* CollisionShape(const control::GeometryDescription& geometry,
                                   const std::string& link_name) {
    btCollisionShape* shape = nullptr;
    const Eigen::Vector3d& size = geometry.size;
    switch (geometry.shape) {
      case control::GeometryShape::kBox:
        shape = new btBoxShape(btVector3(size.x(), size.y(), size.z()) * 0.5);
        break;
      case control::GeometryShape::kCylinder:
        shape = new btCylinderShapeZ(btVector3(size.x(), size.y(), size.z() * 0.5));
        break;
      case control::GeometryShape::kSphere:
        shape = new btSphereShape(size.x());
        break;
      case control::GeometryShape::kMesh:
        shape = HullShape(
            LoadMeshVertices(geometry.mesh_file, size, "link " + link_name + " collision"));
        break;
    }
    if (shape == nullptr)
      throw std::runtime_error("link " + link_name + ": unknown collision shape");
    shape->setMargin(kShapeMargin);
    return Own(shape);
  }

  // Adds the collision geometry of link `link` and of every link fixed to it (not the chain's
  // next link `skip_child` and its subtree) to `compound`; frame_to_link is the pose of `link` in
  // the frame the compound is expressed in.
  void AddColliders(int link, const Eigen::Isometry3d& frame_to_link, const std::string& skip_child,
                    bool is_descendant, btCompoundShape& compound, BodyInfo& info) {
    const control::LinkDescription& l = robot->links()[link];
    for (const control::GeometryDescription& collision : l.collisions) {
      compound.addChildShape(ToBt(frame_to_link * collision.origin),
                             CollisionShape(collision, l.name));
      info.child_is_tool.push_back(is_descendant);
    }
    for (const int j : l.child_joints) {
      const control::JointDescription& joint = robot->joints()[j];
      if (joint.type != control::JointType::kFixed ||
          robot->links()[joint.child_link].name == skip_child) {
        continue;
      }
      AddColliders(joint.child_link, frame_to_link * joint.origin, skip_child, true, compound,
                   info);
    }
  }

  void Build() {
    wrenches.reserve(kReservedWrenches);
    contacts.reserve(kReservedContacts);
    const double dt = options.step_dt;
    if (!(dt > 0.0) || !std::isfinite(dt))
      throw std::runtime_error("BulletWorld: step_dt must be > 0");

    // Pools of 256 contact manifolds and collision algorithms (Bullet's default, 4096 each, zeroes
    // about 5 MB at every world's start): a scene of a few dozen bodies uses a few; past them
    // Bullet allocates from the block pool.
    btDefaultCollisionConstructionInfo pools;
    pools.m_defaultMaxPersistentManifoldPoolSize = 256;
    pools.m_defaultMaxCollisionAlgorithmPoolSize = 256;
    config = std::make_unique<btDefaultCollisionConfiguration>(pools);
    dispatcher = std::make_unique<btCollisionDispatcher>(config.get());
    broadphase = std::make_unique<btDbvtBroadphase>();
    solver = std::make_unique<btMultiBodyConstraintSolver>();
    world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                       solver.get(), config.get());
    world->setGravity(ToBt(model.gravity()));
    // Up to 50 PGS iterations for the contacts and the joint stops; the residual threshold lets
    // the solver stop early when it has converged (joint friction is solved in joint space).
    world->getSolverInfo().m_numIterations = 50;
    world->getSolverInfo().m_leastSquaresResidualThreshold = 1e-12;

    // The multibody: fixed base (its inertia is never used), seven revolute links.
    body = std::make_unique<btMultiBody>(kDof, 1.0, btVector3(1e-3, 1e-3, 1e-3), true, false);
    body->setBasePos(btVector3(0, 0, 0));
    body->setWorldToBaseRot(btQuaternion(0, 0, 0, 1));
    Eigen::Isometry3d parent_link_to_principal = Eigen::Isometry3d::Identity();  // base: L = P
    std::array<PrincipalFrame, kDof> frames;
    for (int i = 0; i < kDof; ++i) {
      const control::Joint& joint = tree_model.joints()[i];
      if (!(joint.inertia.mass > 0.0)) {
        throw std::runtime_error("BulletWorld: link " + joint.link_name + " has no mass");
      }
      frames[i] = Diagonalise(joint.inertia);
      // Pose of the joint (= this link's frame at q = 0) in the parent's principal frame, and of
      // this link's frame in its own principal frame.
      const Eigen::Isometry3d parent_p_to_joint =
          parent_link_to_principal.inverse() * joint.parent_to_joint;
      const Eigen::Isometry3d this_p_to_link = frames[i].link_to_principal.inverse();
      principal_to_link[i] = this_p_to_link;
      const Eigen::Matrix3d rot_parent_to_this =
          this_p_to_link.linear() * parent_p_to_joint.linear().transpose();
      body->setupRevolute(i, joint.inertia.mass, ToBt(frames[i].moments), i - 1,
                          ToBt(rot_parent_to_this),
                          ToBt(Eigen::Vector3d(this_p_to_link.linear() * joint.axis)),
                          ToBt(Eigen::Vector3d(parent_p_to_joint.translation())),
                          ToBt(Eigen::Vector3d(-this_p_to_link.translation())), true);
      parent_link_to_principal = frames[i].link_to_principal;
    }
    body->finalizeMultiDof();
    body->setLinearDamping(0.0);
    body->setAngularDamping(0.0);
    body->setMaxCoordinateVelocity(1e4);  // far above every URDF speed limit
    body->setCanSleep(false);
    body->setHasSelfCollision(options.contacts);
    body->setUseGyroTerm(true);
    world->addMultiBody(body.get());

    // Colliders. Constraints (the joint stops) need link colliders, so with contacts off the
    // colliders exist but collide with nothing.
    const bool colliders = options.contacts || options.joint_limits;
    const int static_group = btBroadphaseProxy::StaticFilter;
    const int static_mask = btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter;
    const int link_group = btBroadphaseProxy::DefaultFilter;
    const int link_mask = options.contacts ? int(btBroadphaseProxy::AllFilter) : 0;
    if (colliders) {
      for (int i = -1; i < kDof; ++i) {
        const std::string name = i < 0 ? model.base_link_name() : model.joints()[i].link_name;
        const int link = robot->FindLink(name);
        if (link < 0) throw std::runtime_error("BulletWorld: URDF has no link " + name);
        const std::string next = i + 1 < kDof ? model.joints()[i + 1].link_name : std::string();
        BodyInfo& info = bodies[i + 1];
        info.name = name;
        auto* compound = new btCompoundShape();
        Own(compound);
        const Eigen::Isometry3d p_to_link =
            i < 0 ? Eigen::Isometry3d::Identity() : principal_to_link[i];
        AddColliders(link, p_to_link, next, false, *compound, info);
        if (compound->getNumChildShapes() == 0) continue;
        auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), i);
        collider->setCollisionShape(compound);
        collider->setFriction(0.5);
        if (i < 0) {
          body->setBaseCollider(collider.get());
          world->addCollisionObject(collider.get(), options.contacts ? static_group : link_group,
                                    options.contacts ? static_mask : 0);
        } else {
          body->getLink(i).m_collider = collider.get();
          world->addCollisionObject(collider.get(), link_group, link_mask);
        }
        link_colliders.push_back(std::move(collider));
      }
    }

    if (options.contacts) {
      if (options.table) {
        const Eigen::Vector3d half = 0.5 * TableSize();
        auto* shape = Own(new btBoxShape(btVector3(half.x(), half.y(), half.z())));
        shape->setMargin(kShapeMargin);
        AddStatic("table", shape, TableCentre());
      }
      for (const ObstacleDesc& ob : options.obstacles) AddObstacle(ob);
    }

    if (options.joint_friction) {
      for (int i = 0; i < kDof; ++i) {
        if (!(options.coulomb_friction[i] >= 0.0) || !(options.viscous_friction[i] >= 0.0)) {
          throw std::runtime_error("BulletWorld: friction values must be >= 0 (joint " +
                                   std::to_string(i + 1) + ")");
        }
      }
    }

    if (options.joint_limits) {
      // The hard stops: one-sided constraints at the URDF limits, solved with the contacts.
      for (int i = 0; i < kDof; ++i) {
        const control::JointLimits& lim = model.joints()[i].limits;
        auto stop =
            std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), i, lim.lower, lim.upper);
        world->addMultiBodyConstraint(stop.get());
        stops.push_back(std::move(stop));
      }
    }

    SetState(options.initial_q, options.initial_dq);
  }

  void AddStatic(const std::string& name, btCollisionShape* shape, const Eigen::Vector3d& pos) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape);
    object->setWorldTransform(btTransform(btQuaternion(0, 0, 0, 1), ToBt(pos)));
    object->setCollisionFlags(object->getCollisionFlags() | btCollisionObject::CF_STATIC_OBJECT);
    object->setFriction(0.5);
    object->setUserIndex(static_cast<int>(static_names.size()));
    static_names.push_back(name);
    world->addCollisionObject(object.get(), btBroadphaseProxy::StaticFilter,
                              btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    statics.push_back(std::move(object));
  }

  void AddObstacle(const ObstacleDesc& ob) {
    const std::string what = "BulletWorld: obstacle '" + ob.name + "'";
    if (!ob.position.allFinite()) throw std::runtime_error(what + ": position must be finite");
    btCollisionShape* shape = nullptr;
    switch (ob.shape) {
      case ObstacleShape::kBox:
        if (!(ob.size.minCoeff() > 0.0) || !ob.size.allFinite()) {
          throw std::runtime_error(what + ": box size must be positive");
        }
        shape = new btBoxShape(ToBt(Eigen::Vector3d(ob.size * 0.5)));
        break;
      case ObstacleShape::kCylinder:
        if (!(ob.radius > 0.0) || !(ob.length > 0.0)) {
          throw std::runtime_error(what + ": cylinder radius and length must be positive");
        }
        shape = new btCylinderShapeZ(btVector3(ob.radius, ob.radius, ob.length * 0.5));
        break;
      case ObstacleShape::kSphere:
        if (!(ob.radius > 0.0)) throw std::runtime_error(what + ": sphere radius must be positive");
        shape = new btSphereShape(ob.radius);
        break;
      case ObstacleShape::kMesh: {
        if (!(ob.scale > 0.0)) throw std::runtime_error(what + ": mesh scale must be positive");
        shape =
            HullShape(LoadMeshVertices(ob.mesh_file, Eigen::Vector3d::Constant(ob.scale), what));
        break;
      }
    }
    if (shape == nullptr) throw std::runtime_error(what + ": unknown shape");
    shape->setMargin(kShapeMargin);
    AddStatic(ob.name, Own(shape), ob.position);
  }

  void SetState(const Vector7& q0, const Vector7& dq0) {
    for (int i = 0; i < kDof; ++i) {
      body->setJointPos(i, q0[i]);
      body->setJointVel(i, dq0[i]);
    }
    RefreshState();
    body->forwardKinematics(scratch_q, scratch_m);
    body->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
  }

  // Reads the joint state back from Bullet (stepSimulation has already updated the link transforms
  // and colliders); our model's frames follow lazily, only when a wrench or a contact needs them.
  void RefreshState() {
    for (int i = 0; i < kDof; ++i) {
      q[i] = body->getJointPos(i);
      dq[i] = body->getJointVel(i);
    }
    fk_valid = false;
  }

  // Our model's frames at the current q (the start of the next step).
  void EnsureFrames() {
    if (fk_valid) return;
    control::ForwardKinematics(model, data, q);
    fk_valid = true;
  }

  Eigen::Isometry3d LinkPose(int i) const {
    return ToEigen(body->getLink(i).m_cachedWorldTransform) * principal_to_link[i];
  }

  // tau_ext += -J_p^T [F; T] for a wrench at a world point on link i (J at the start state).
  void AccumulateExternal(int i, const Eigen::Vector3d& point_in_link, const Eigen::Vector3d& f,
                          const Eigen::Vector3d& t) {
    EnsureFrames();
    const control::Matrix6x7 jac = control::PointJacobian(model, data, i, point_in_link);
    control::Vector6 w;
    w << f, t;
    tau_ext.noalias() -= jac.transpose() * w;
  }

  // Joint friction for the coming step, solved in joint space with our model (whose dynamics are
  // Bullet's to round-off): the step is semi-implicit Euler, dq1 = dq0 + dt B^-1 (tau - bias), so
  // the Coulomb impulses p (|p_i| <= Fs_i dt) that bring dq1 closest to rest in the kinetic-energy
  // metric are those of the box-constrained problem min 0.5 p' B^-1 p + p' dq1_free, solved by
  // projected Gauss-Seidel (each joint sticks, or slips against its motion at Fs). Viscous friction
  // enters first, implicitly per joint: -Fv / (1 + Fv dt (B^-1)_ii) dq. Contacts are not known
  // before the step, so a step in contact sees them one step late.
  // `acceleration` receives the joint acceleration of the coming step in our model,
  // (velocity after the impulses - dq) / dt.
  Vector7 FrictionTorque(double dt, Vector7& acceleration) {
    // B^-1 changes by about 1 % per 0.01 rad: it is refreshed when a joint has moved that far. The
    // free velocity below is exact, so the only effect is a residual of that order on the impulses.
    constexpr double kInertiaRefresh = 0.01;  // rad
    if ((q - inverse_inertia_q).cwiseAbs().maxCoeff() > kInertiaRefresh) {
      control::ComputeMassMatrix(model, data, q);
      inverse_inertia = data.mass_matrix.llt().solve(control::Matrix7::Identity());
      inverse_inertia_q = q;
    }
    const control::Matrix7& inverse = inverse_inertia;
    Vector7 torque = Vector7::Zero();
    for (int i = 0; i < kDof; ++i) {
      const double fv = options.viscous_friction[i];
      torque[i] = -fv / (1.0 + fv * dt * inverse(i, i)) * dq[i];
    }
    // The velocity after the step without Coulomb friction (gravity, Coriolis, the wrenches).
    const Vector7 free_acceleration =
        control::ForwardDynamics(model, data, q, dq, tau + torque - tau_ext);
    fk_valid = true;  // ForwardDynamics left data's frames at q
    Vector7 velocity = dq + dt * free_acceleration;
    Vector7 impulse = Vector7::Zero();
    for (int iteration = 0; iteration < 100; ++iteration) {
      double change = 0.0;
      for (int i = 0; i < kDof; ++i) {
        const double limit = options.coulomb_friction[i] * dt;
        const double wanted = std::clamp(impulse[i] - velocity[i] / inverse(i, i), -limit, limit);
        const double delta = wanted - impulse[i];
        if (delta == 0.0) continue;
        velocity += inverse.col(i) * delta;
        impulse[i] = wanted;
        change = std::max(change, std::abs(delta) / std::max(limit, 1e-300));
      }
      if (change < 1e-12) break;
    }
    acceleration = (velocity - dq) / dt;
    return torque + impulse / dt;
  }

  // The geared drives on the folded tree: the joint torque that gives the tree, over this step,
  // the geared model's acceleration a = B_g^-1 (tau + tau_wrench - h_g). The tree then needs
  // B_f a + h_f (Newton-Euler on the folded model, which is Bullet's to round-off) in all, of which
  // `applied` and the wrenches' joint torque (-tau_ext before the contacts) are already there.
  // With joint friction, a is the friction solve's: its velocity after the Coulomb impulses is the
  // one the step then reaches exactly (its B^-1 is refreshed every 0.01 rad, so the Coulomb torque
  // the geared arm feels is within about 1 % of the solve's). Contacts are solved by Bullet on the
  // tree's inertia (docs/robot_model.md, "Drives in Bullet").
  Vector7 GearedDriveTorque(const Vector7& applied, const Vector7* friction_acceleration) {
    const Vector7 total = applied - tau_ext;
    Vector7 acceleration;
    if (friction_acceleration != nullptr) {
      acceleration = *friction_acceleration;
    } else {
      acceleration = control::ForwardDynamics(model, data, q, dq, total);
      fk_valid = true;  // ForwardDynamics left the frames of q in data
    }
    return control::Rnea(tree_model, tree_data, q, dq, acceleration, true) - total;
  }

  void Step() {
    const double dt = options.step_dt;
    tau_ext.setZero();
    for (const Wrench& w : wrenches) {
      EnsureFrames();
      const Eigen::Isometry3d& pose = data.link_pose_world[w.link];
      const Eigen::Vector3d com = pose * model.joints()[w.link].inertia.com;
      const Eigen::Vector3d p = pose * w.point;
      body->addLinkForce(w.link, ToBt(w.force));
      body->addLinkTorque(w.link, ToBt(Eigen::Vector3d(w.torque + (p - com).cross(w.force))));
      AccumulateExternal(w.link, w.point, w.force, w.torque);
    }
    wrenches.clear();
    Vector7 applied = tau;
    Vector7 friction_acceleration;
    if (options.joint_friction) applied += FrictionTorque(dt, friction_acceleration);
    if (geared) {
      applied +=
          GearedDriveTorque(applied, options.joint_friction ? &friction_acceleration : nullptr);
    }
    for (int i = 0; i < kDof; ++i) body->addJointTorque(i, applied[i]);
    world->stepSimulation(dt, 0, dt);
    CollectContacts(dt);
    time += dt;
    RefreshState();
  }

  // Name and link index (-1 base, -2 not the robot) of a collision object.
  int RobotLink(const btCollisionObject* object) const {
    const btMultiBodyLinkCollider* collider = btMultiBodyLinkCollider::upcast(object);
    if (collider != nullptr && collider->m_multiBody == body.get()) return collider->m_link;
    return -2;
  }

  std::string_view Name(const btCollisionObject* object) const {
    const int link = RobotLink(object);
    if (link >= -1) return bodies[link + 1].name;
    const int index = object->getUserIndex();
    if (index >= 0 && index < static_cast<int>(static_names.size())) return static_names[index];
    return "unknown";
  }

  // Contacts of the step just taken: the manifold points hold the start-of-step positions at
  // which the solver applied its impulses.
  void CollectContacts(double dt) {
    contacts.clear();
    tool_contact = false;
    const int manifolds = dispatcher->getNumManifolds();
    for (int m = 0; m < manifolds; ++m) {
      const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
      const btCollisionObject* objects[2] = {manifold->getBody0(), manifold->getBody1()};
      for (int side = 0; side < 2; ++side) {
        const int link = RobotLink(objects[side]);
        if (link < 0) continue;  // not the robot, or the fixed base (no joint torque)
        const std::string_view other = Name(objects[1 - side]);
        const bool other_is_static = RobotLink(objects[1 - side]) == -2;
        for (int k = 0; k < manifold->getNumContacts(); ++k) {
          const btManifoldPoint& pt = manifold->getContactPoint(k);
          if (pt.getDistance() > 0.0 && pt.getAppliedImpulse() == 0.0) continue;
          // Bullet's normal on B points from B to A: the impulse pushes A along it.
          const double sign = side == 0 ? 1.0 : -1.0;
          const btVector3 impulse = pt.m_normalWorldOnB * pt.getAppliedImpulse() +
                                    pt.m_lateralFrictionDir1 * pt.m_appliedImpulseLateral1 +
                                    pt.m_lateralFrictionDir2 * pt.m_appliedImpulseLateral2;
          Contact c;
          c.link_index = link;
          const int child = side == 0 ? pt.m_index0 : pt.m_index1;
          const auto& is_tool = bodies[link + 1].child_is_tool;
          c.on_tool = child >= 0 && child < static_cast<int>(is_tool.size()) && is_tool[child];
          c.other = other;
          c.point_world = ToEigen(side == 0 ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB());
          c.normal_world = sign * ToEigen(pt.m_normalWorldOnB);
          c.force_world = sign * ToEigen(impulse) / dt;
          EnsureFrames();
          const Eigen::Vector3d point_in_link =
              data.link_pose_world[link].inverse() * c.point_world;
          AccumulateExternal(link, point_in_link, c.force_world, Eigen::Vector3d::Zero());
          if (c.on_tool && other_is_static) tool_contact = true;
          contacts.push_back(c);
        }
      }
    }
  }
};

BulletWorld::BulletWorld(const WorldOptions& options) : impl_(std::make_unique<Impl>(options)) {
  impl_->Build();
}

BulletWorld::~BulletWorld() = default;

void BulletWorld::SetJointTorques(const control::Vector7& tau) { impl_->tau = tau; }

void BulletWorld::AddWrench(int link_index, const Eigen::Vector3d& point_in_link,
                            const Eigen::Vector3d& force_world,
                            const Eigen::Vector3d& torque_world) {
  if (link_index < 0 || link_index >= kDof) {
    throw std::invalid_argument("BulletWorld::AddWrench: link index " + std::to_string(link_index) +
                                " outside 0..6");
  }
  impl_->wrenches.push_back({link_index, point_in_link, force_world, torque_world});
}

void BulletWorld::Step() { impl_->Step(); }
double BulletWorld::time() const { return impl_->time; }
const control::Vector7& BulletWorld::q() const { return impl_->q; }
const control::Vector7& BulletWorld::dq() const { return impl_->dq; }

Eigen::Isometry3d BulletWorld::LinkPose(int link_index) const {
  if (link_index < 0 || link_index >= kDof) {
    throw std::invalid_argument("BulletWorld::LinkPose: link index " + std::to_string(link_index) +
                                " outside 0..6");
  }
  return impl_->LinkPose(link_index);
}

const std::vector<Contact>& BulletWorld::contacts() const { return impl_->contacts; }
bool BulletWorld::tool_in_contact() const { return impl_->tool_contact; }
const control::Vector7& BulletWorld::external_torque() const { return impl_->tau_ext; }
const control::RobotModel& BulletWorld::model() const { return impl_->model; }

}  // namespace hrisim::physics
