#include "sim/world.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numbers>
#include <utility>

#include "common/check.h"

namespace ubsrl::sim {
namespace {

constexpr double kHalfHeight = 0.25;  // every shape spans z in [-0.25, 0.25]
constexpr double kParkDistance = 1e4;

void InitOdeOnce() {
  static std::once_flag once;
  std::call_once(once, [] { dInitODE2(0); });
  thread_local bool thread_ready = false;
  if (!thread_ready) {
    dAllocateODEDataForThread(dAllocateMaskAll);
    thread_ready = true;
  }
}

void* TagData(int tag) { return reinterpret_cast<void*>(static_cast<intptr_t>(tag)); }
int TagIndex(dGeomID g) { return static_cast<int>(reinterpret_cast<intptr_t>(dGeomGetData(g))); }

}  // namespace

World::World(const Options& options) : options_(options) {
  InitOdeOnce();
  world_ = dWorldCreate();
  dWorldSetGravity(world_, 0, 0, 0);
  dWorldSetQuickStepNumIterations(world_, options_.solver_iterations);
  dWorldSetERP(world_, 0.2);
  dWorldSetCFM(world_, 1e-5);
  dWorldSetAutoDisableFlag(world_, 0);
  threading_ = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(world_, dThreadingImplementationGetFunctions(threading_),
                                       threading_);
  space_ = dSimpleSpaceCreate(nullptr);
  ray_space_ = dSimpleSpaceCreate(nullptr);
  contact_group_ = dJointGroupCreate(0);
  // Reserve step memory up front so that Step() does not grow ODE's arena mid-episode.
  dWorldStepReserveInfo reserve{};
  reserve.struct_size = sizeof(reserve);
  reserve.reserve_factor = 1.5f;
  reserve.reserve_minimum = 1u << 20;
  dWorldSetStepMemoryReservationPolicy(world_, &reserve);
}

World::~World() {
  dJointGroupDestroy(contact_group_);
  dSpaceDestroy(ray_space_);  // destroys the rays (cleanup mode on by default)
  dSpaceDestroy(space_);      // destroys every geom in it
  dWorldSetStepThreadingImplementation(world_, nullptr, nullptr);
  dThreadingFreeImplementation(threading_);
  dWorldDestroy(world_);  // destroys bodies and plane joints
}

World::GeomId World::AddStatic(dGeomID geom, GeomKind kind, int index) {
  tags_.push_back({kind, index, -1});
  dGeomSetData(geom, TagData(static_cast<int>(tags_.size()) - 1));
  statics_.push_back(geom);
  Park(static_cast<GeomId>(statics_.size()) - 1);
  return static_cast<GeomId>(statics_.size()) - 1;
}

World::GeomId World::AddStaticBox(GeomKind kind, int index, Vec2 half) {
  return AddStatic(dCreateBox(space_, 2 * half.x, 2 * half.y, 2 * kHalfHeight), kind, index);
}

World::GeomId World::AddStaticCylinder(GeomKind kind, int index, double radius) {
  return AddStatic(dCreateCylinder(space_, radius, 2 * kHalfHeight), kind, index);
}

World::GeomId World::AddStaticSphere(GeomKind kind, int index, double radius) {
  return AddStatic(dCreateSphere(space_, radius), kind, index);
}

void World::PlaceStatic(GeomId geom, Vec2 position, double yaw) {
  dGeomID g = statics_[geom];
  dGeomSetPosition(g, position.x, position.y, 0);
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0, 0, 1, yaw);
  dGeomSetRotation(g, r);
}

void World::Park(GeomId geom) {
  dGeomSetPosition(statics_[geom], kParkDistance + 10.0 * geom, kParkDistance, 0);
}

World::BodyId World::AddBody(dGeomID geom, GeomKind kind, int index, double mass, bool kinematic,
                             bool is_box, Vec2 half, double radius) {
  const int id = static_cast<int>(bodies_.size());
  Body b;
  b.body = dBodyCreate(world_);
  b.geom = geom;
  b.kinematic = kinematic;
  dMass m;
  if (is_box) {
    dMassSetBoxTotal(&m, mass, 2 * half.x, 2 * half.y, 2 * kHalfHeight);
  } else {
    dMassSetSphereTotal(&m, mass, radius);
  }
  dBodySetMass(b.body, &m);
  dGeomSetBody(geom, b.body);
  if (kinematic) {
    dBodySetKinematic(b.body);
  } else {
    dJointID plane = dJointCreatePlane2D(world_, nullptr);
    dJointAttach(plane, b.body, nullptr);
  }
  tags_.push_back({kind, index, id});
  dGeomSetData(geom, TagData(static_cast<int>(tags_.size()) - 1));
  bodies_.push_back(b);
  SetBodyPose(id, {kParkDistance, -kParkDistance - 10.0 * id}, 0.0);
  return id;
}

World::BodyId World::AddDiscBody(GeomKind kind, int index, double radius, double mass,
                                 bool kinematic) {
  return AddBody(dCreateSphere(space_, radius), kind, index, mass, kinematic, false, {}, radius);
}

World::BodyId World::AddBoxBody(GeomKind kind, int index, Vec2 half, double mass, bool kinematic) {
  return AddBody(dCreateBox(space_, 2 * half.x, 2 * half.y, 2 * kHalfHeight), kind, index, mass,
                 kinematic, true, half, 0.0);
}

void World::SetBodyPose(BodyId body, Vec2 position, double yaw) {
  dBodyID b = bodies_[body].body;
  dBodySetPosition(b, position.x, position.y, 0);
  dQuaternion q = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
  dBodySetQuaternion(b, q);
}

void World::SetBodyVelocity(BodyId body, Vec2 velocity, double omega) {
  dBodyID b = bodies_[body].body;
  dBodySetLinearVel(b, velocity.x, velocity.y, 0);
  dBodySetAngularVel(b, 0, 0, omega);
}

void World::AddForce(BodyId body, Vec2 force) {
  dBodyAddForce(bodies_[body].body, force.x, force.y, 0);
}

void World::AddTorque(BodyId body, double torque_z) {
  dBodyAddTorque(bodies_[body].body, 0, 0, torque_z);
}

Vec2 World::BodyPosition(BodyId body) const {
  const dReal* p = dBodyGetPosition(bodies_[body].body);
  return {p[0], p[1]};
}

double World::BodyYaw(BodyId body) const {
  const dReal* q = dBodyGetQuaternion(bodies_[body].body);  // (w, x, y, z), yaw-only
  return 2.0 * std::atan2(q[3], q[0]);
}

Vec2 World::BodyVelocity(BodyId body) const {
  const dReal* v = dBodyGetLinearVel(bodies_[body].body);
  return {v[0], v[1]};
}

double World::BodyOmega(BodyId body) const { return dBodyGetAngularVel(bodies_[body].body)[2]; }

double World::BodyMass(BodyId body) const {
  dMass m;
  dBodyGetMass(bodies_[body].body, &m);
  return m.mass;
}

double World::BodyInertiaZ(BodyId body) const {
  dMass m;
  dBodyGetMass(bodies_[body].body, &m);
  return m.I[10];  // I_zz (row 2, column 2 of the 3x4 layout)
}

void World::ClearContacts() {
  for (Body& b : bodies_) b.num_contacts = 0;
}

void World::RecordContact(int body, const Tag& other) {
  Body& b = bodies_[body];
  for (int i = 0; i < b.num_contacts; ++i) {
    if (b.contacts[i].kind == other.kind && b.contacts[i].index == other.index) return;
  }
  if (b.num_contacts < kMaxContacts) b.contacts[b.num_contacts++] = {other.kind, other.index};
}

void World::NearCallback(void* data, dGeomID a, dGeomID b) {
  auto* self = static_cast<World*>(data);
  dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
  const bool dyn_a = ba != nullptr && !dBodyIsKinematic(ba);
  const bool dyn_b = bb != nullptr && !dBodyIsKinematic(bb);
  if (!dyn_a && !dyn_b) return;  // static/kinematic pairs never interact
  constexpr int kMaxPoints = 4;
  dContactGeom points[kMaxPoints];
  const int n = dCollide(a, b, kMaxPoints, points, sizeof(dContactGeom));
  if (n == 0) return;
  const Tag& ta = self->tags_[TagIndex(a)];
  const Tag& tb = self->tags_[TagIndex(b)];
  if (ta.body >= 0) self->RecordContact(ta.body, tb);
  if (tb.body >= 0) self->RecordContact(tb.body, ta);
  for (int i = 0; i < n; ++i) {
    dContact c{};
    c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
    c.surface.mu = self->options_.friction;
    c.surface.soft_erp = 0.3;
    c.surface.soft_cfm = 1e-4;
    c.geom = points[i];
    dJointID j = dJointCreateContact(self->world_, self->contact_group_, &c);
    dJointAttach(j, ba, bb);
  }
}

void World::WarmUp() {
  // The contact group allocates its first block at the first contact ever made.
  dContact c{};
  dJointCreateContact(world_, contact_group_, &c);
  dJointGroupEmpty(contact_group_);
  dWorldQuickStep(world_, options_.dt);
  for (Body& b : bodies_) {
    dBodySetForce(b.body, 0, 0, 0);
    dBodySetTorque(b.body, 0, 0, 0);
  }
}

void World::Step() {
  ClearContacts();
  dSpaceCollide(space_, this, &World::NearCallback);
  dWorldQuickStep(world_, options_.dt);
  dJointGroupEmpty(contact_group_);
  last_planar_correction_ = 0.0;
  for (Body& b : bodies_) {
    if (b.kinematic) continue;
    // Plane2D keeps z and the tilt rates near zero; remove the residual drift exactly.
    last_planar_correction_ = std::max(last_planar_correction_, BodyOffPlane(&b - bodies_.data()));
    const dReal* p = dBodyGetPosition(b.body);
    dBodySetPosition(b.body, p[0], p[1], 0);
    const dReal* q = dBodyGetQuaternion(b.body);
    const double yaw = 2.0 * std::atan2(q[3], q[0]);
    dQuaternion flat = {std::cos(yaw / 2), 0, 0, std::sin(yaw / 2)};
    dBodySetQuaternion(b.body, flat);
    const dReal* v = dBodyGetLinearVel(b.body);
    dBodySetLinearVel(b.body, v[0], v[1], 0);
    const dReal* w = dBodyGetAngularVel(b.body);
    dBodySetAngularVel(b.body, 0, 0, w[2]);
  }
}

double World::BodyOffPlane(BodyId body) const {
  dBodyID b = bodies_[body].body;
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  const dReal* v = dBodyGetLinearVel(b);
  const dReal* w = dBodyGetAngularVel(b);
  double m = std::abs(p[2]);
  for (double x : {q[1], q[2], v[2], w[0], w[1]}) m = std::max(m, std::abs(x));
  return m;
}

std::span<const Contact> World::Contacts(BodyId body) const {
  const Body& b = bodies_[body];
  return {b.contacts.data(), static_cast<size_t>(b.num_contacts)};
}

bool World::Touched(BodyId body, GeomKind kind) const {
  for (const Contact& c : Contacts(body)) {
    if (c.kind == kind) return true;
  }
  return false;
}

World::FanId World::AddRayFan(BodyId owner, int num_rays, double range, uint32_t kind_mask) {
  UBSRL_CHECK(num_rays > 0 && range > 0, "a ray fan needs rays and a range");
  Fan fan{owner, static_cast<int>(rays_.size()), num_rays, range, kind_mask};
  for (int i = 0; i < num_rays; ++i) {
    dGeomID ray = dCreateRay(ray_space_, range);
    dGeomRaySetFirstContact(ray, 0);
    dGeomRaySetBackfaceCull(ray, 1);
    dGeomRaySetClosestHit(ray, 1);
    dGeomSetData(ray, TagData(static_cast<int>(rays_.size())));
    rays_.push_back(ray);
    ray_fan_.push_back(static_cast<int>(fans_.size()));
    ray_dist_.push_back(range);
    closeness_.push_back(0.0f);
  }
  fans_.push_back(fan);
  return static_cast<FanId>(fans_.size()) - 1;
}

void World::RayCallback(void* data, dGeomID a, dGeomID b) {
  auto* self = static_cast<World*>(data);
  // dSpaceCollide2(ray_space_, space_) hands over (ray, solid) pairs, in either order.
  if (dGeomGetClass(a) != dRayClass) std::swap(a, b);
  const int ray = TagIndex(a);
  const Fan& fan = self->fans_[self->ray_fan_[ray]];
  const Tag& hit = self->tags_[TagIndex(b)];
  if (hit.body == fan.owner) return;
  if ((fan.kind_mask & KindBit(hit.kind)) == 0) return;
  dContactGeom contact;
  if (dCollide(a, b, 1, &contact, sizeof(dContactGeom)) == 1) {
    if (contact.depth < self->ray_dist_[ray]) self->ray_dist_[ray] = contact.depth;
  }
}

void World::CastRays() {
  for (const Fan& fan : fans_) {
    const Vec2 p = BodyPosition(fan.owner);
    const double yaw = BodyYaw(fan.owner);
    const double step = 2.0 * std::numbers::pi / fan.num_rays;
    for (int i = 0; i < fan.num_rays; ++i) {
      const double a = yaw + step * i;
      dGeomRaySet(rays_[fan.first_ray + i], p.x, p.y, 0, std::cos(a), std::sin(a), 0);
      ray_dist_[fan.first_ray + i] = fan.range;
    }
  }
  dSpaceCollide2(reinterpret_cast<dGeomID>(ray_space_), reinterpret_cast<dGeomID>(space_), this,
                 &World::RayCallback);
  for (const Fan& fan : fans_) {
    for (int i = fan.first_ray; i < fan.first_ray + fan.num_rays; ++i) {
      closeness_[i] = static_cast<float>(std::max(0.0, fan.range - ray_dist_[i]) / fan.range);
    }
  }
}

std::span<const float> World::FanCloseness(FanId fan) const {
  const Fan& f = fans_[fan];
  return {closeness_.data() + f.first_ray, static_cast<size_t>(f.num_rays)};
}

}  // namespace ubsrl::sim
