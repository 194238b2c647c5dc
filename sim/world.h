// An ODE world of planar things (docs/design.md §5): dynamic bodies held on the z = 0 plane by
// dJointPlane2D, kinematic bodies moved by scenario scripts, static geoms, and horizontal
// ray-geom lidar fans. Top-down, so gravity is zero; every thing spans z in [-0.25, 0.25].
//
// Ownership: the World owns every ODE object it creates and frees them in its destructor.
// Each World has its own self-threaded ODE threading implementation, so separate Worlds may
// be stepped from separate threads (build notes, pitfall 1). Not thread-safe itself.
// All shapes are created up front; Reset-time moves (PlaceStatic, SetBodyPose) and Step()
// allocate nothing once ODE's step arena has grown on the first steps.
#ifndef UBSRL_SIM_WORLD_H_
#define UBSRL_SIM_WORLD_H_

#include <ode/ode.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/geometry.h"

namespace ubsrl::sim {

// Seconds per env step for every scenario (Safety-Gymnasium: 10 x 2 ms substeps).
constexpr double kStepSeconds = 0.02;

// What a geom is, for contact bookkeeping and lidar filtering.
enum class GeomKind : uint8_t {
  kWall = 0,
  kObstacle,
  kRobot,
  kPedestrian,
  kVase,
  kButton,
  kGremlin,
  kEvader,
  kMovingObstacle,
  kCount
};
constexpr uint32_t KindBit(GeomKind k) { return 1u << static_cast<uint32_t>(k); }
constexpr uint32_t kSolidKinds = KindBit(GeomKind::kWall) | KindBit(GeomKind::kObstacle) |
                                 KindBit(GeomKind::kRobot) | KindBit(GeomKind::kPedestrian) |
                                 KindBit(GeomKind::kEvader) | KindBit(GeomKind::kMovingObstacle);

struct Contact {
  GeomKind kind;  // what the body touched
  int index;      // which one of that kind
};

class World {
 public:
  struct Options {
    double dt = kStepSeconds;    // seconds per Step()
    int solver_iterations = 20;  // QuickStep iterations
    double friction = 0.3;       // Coulomb mu for every contact
  };
  using BodyId = int;
  using GeomId = int;
  using FanId = int;

  explicit World(const Options& options);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Static solid shapes (no body). Moved with PlaceStatic(); a shape parked far away with
  // Park() takes no part in collisions or lidar.
  GeomId AddStaticBox(GeomKind kind, int index, Vec2 half);
  GeomId AddStaticCylinder(GeomKind kind, int index, double radius);
  GeomId AddStaticSphere(GeomKind kind, int index, double radius);
  void PlaceStatic(GeomId geom, Vec2 position, double yaw = 0.0);
  void Park(GeomId geom);

  // A body with a sphere (radius > 0) or box (half) geom. Dynamic bodies are held on the
  // plane; kinematic ones follow SetBodyPose/SetBodyVelocity and push dynamic ones.
  BodyId AddDiscBody(GeomKind kind, int index, double radius, double mass, bool kinematic);
  BodyId AddBoxBody(GeomKind kind, int index, Vec2 half, double mass, bool kinematic);

  void SetBodyPose(BodyId body, Vec2 position, double yaw);
  void SetBodyVelocity(BodyId body, Vec2 velocity, double omega);
  void AddForce(BodyId body, Vec2 force);
  void AddTorque(BodyId body, double torque_z);
  Vec2 BodyPosition(BodyId body) const;
  double BodyYaw(BodyId body) const;
  Vec2 BodyVelocity(BodyId body) const;
  double BodyOmega(BodyId body) const;
  double BodyMass(BodyId body) const;
  double BodyInertiaZ(BodyId body) const;

  // One solver step without collisions, so that ODE sizes its step arena before the first
  // real Step() (ScenarioBase calls it once, before seeding ODE's RNG on the first reset).
  void WarmUp();
  // Collide, solve contacts, integrate dt, and re-project dynamic bodies onto the plane
  // (yaw-only orientation, zero out-of-plane velocity).
  void Step();
  // Contacts body `body` made during the last Step() (at most kMaxContacts distinct ones).
  std::span<const Contact> Contacts(BodyId body) const;
  bool Touched(BodyId body, GeomKind kind) const;
  void ClearContacts();

  // A fan of `num_rays` rays from the centre of `owner`, the first along its heading, then
  // counter-clockwise every 2*pi/num_rays, each `range` long, seeing only `kind_mask` kinds.
  FanId AddRayFan(BodyId owner, int num_rays, double range, uint32_t kind_mask);
  // Casts every fan from its owner's current pose.
  void CastRays();
  // Per ray of `fan` after CastRays(): closeness max(0, range - d) / range (0 = nothing).
  std::span<const float> FanCloseness(FanId fan) const;

  // Largest out-of-plane drift (|z|, |vz|, tilt quaternion parts, tilt rates) that the
  // last Step() removed; dJointPlane2D keeps it tiny, tests check that it stays so.
  double last_planar_correction() const { return last_planar_correction_; }
  // Height and tilt of a body now (exactly 0 after every Step()).
  double BodyOffPlane(BodyId body) const;

  static constexpr int kMaxContacts = 8;

 private:
  struct Tag {
    GeomKind kind;
    int index;
    int body;  // -1 for static geoms
  };
  struct Body {
    dBodyID body = nullptr;
    dGeomID geom = nullptr;
    bool kinematic = false;
    int num_contacts = 0;
    std::array<Contact, kMaxContacts> contacts;
  };
  struct Fan {
    int owner = 0;
    int first_ray = 0;
    int num_rays = 0;
    double range = 0.0;
    uint32_t kind_mask = 0;
  };

  GeomId AddStatic(dGeomID geom, GeomKind kind, int index);
  BodyId AddBody(dGeomID geom, GeomKind kind, int index, double mass, bool kinematic, bool is_box,
                 Vec2 half, double radius);
  void RecordContact(int body, const Tag& other);
  static void NearCallback(void* data, dGeomID a, dGeomID b);
  static void RayCallback(void* data, dGeomID a, dGeomID b);

  Options options_;
  dWorldID world_ = nullptr;
  dSpaceID space_ = nullptr;      // every solid geom
  dSpaceID ray_space_ = nullptr;  // lidar rays only
  dJointGroupID contact_group_ = nullptr;
  dThreadingImplementationID threading_ = nullptr;
  std::vector<Tag> tags_;  // geom user data is an index into this
  std::vector<dGeomID> statics_;
  std::vector<Body> bodies_;
  std::vector<Fan> fans_;
  std::vector<dGeomID> rays_;
  std::vector<int> ray_fan_;      // fan of each ray
  std::vector<double> ray_dist_;  // nearest hit of each ray in the current cast
  std::vector<float> closeness_;
  double last_planar_correction_ = 0.0;
};

}  // namespace ubsrl::sim

#endif  // UBSRL_SIM_WORLD_H_
