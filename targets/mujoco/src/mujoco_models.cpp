#include "iwpgpe_mujoco/mujoco_models.hpp"

#include <Eigen/Geometry>
#include <cstdio>
#include <cstring>
#include <memory>

namespace iwpgpe::sim::mujoco {
namespace {

int g_warnings = 0;

void on_warning(const char* msg) {
  ++g_warnings;
  std::fprintf(stderr, "MuJoCo warning: %s\n", msg);
}
void on_error(const char* msg) {
  std::fprintf(stderr, "MuJoCo error: %s\n", msg);
  std::abort();
}

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }

// The opening both models share: the model's name, angles in radians,
// inertias given (not from the geoms), and the sim plants' integration (1 ms
// RK4, no contacts) under `gravity` (the vector, as MJCF text: the arm's
// world is y-up, the cart-pole's z-up).
std::string mjcf_opening(const char* model, const std::string& gravity) {
  std::string x;
  x += std::string("<mujoco model=\"") + model + "\">\n";
  x += "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n";
  x += "  <option timestep=\"0.001\" integrator=\"RK4\" gravity=\"" + gravity +
       "\">\n    <flag contact=\"disable\"/>\n  </option>\n";
  return x;
}

}  // namespace

int mujoco_warning_count() { return g_warnings; }

std::string arm_mjcf(const ArmParams<double>& p, bool with_target) {
  static const char* const kColors[5] = {"0.6 0.6 0.65 1", "0.3 0.3 0.35 1", "0.3 0.3 0.35 1",
                                         "0.2 0.45 0.8 1", "0.2 0.6 0.9 1"};
  std::string x = mjcf_opening("cbi_arm", "0 " + num(-p.gravity_m_s2) + " 0");
  x += "  <visual><global offwidth=\"960\" offheight=\"720\"/></visual>\n";
  x += "  <worldbody>\n";
  x += "    <light pos=\"1.5 2.5 1.5\" dir=\"-1 -2 -1\" diffuse=\"0.8 0.8 0.8\"/>\n";
  x += "    <geom name=\"floor\" type=\"plane\" pos=\"0 -0.82 0\" zaxis=\"0 1 0\" size=\"2 2 0.1\" "
       "rgba=\"0.85 0.85 0.8 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  x += "    <geom name=\"pelvis\" type=\"box\" pos=\"0 -0.1 0\" size=\"0.1 0.08 0.16\" "
       "rgba=\"0.5 0.5 0.55 1\" contype=\"0\" conaffinity=\"0\"/>\n";
  if (with_target) {
    x += "    <site name=\"target\" type=\"sphere\" pos=\"0.5 0.7 0\" size=\"0.04\" rgba=\"0.9 0.1 0.1 1\"/>\n";
    // A fixed camera front-left of the robot, looking at the arm (y up).
    const Eigen::Vector3d cam(1.8, 1.0, -1.7), look(0.2, 0.25, -0.1), up(0, 1, 0);
    const Eigen::Vector3d fwd = (look - cam).normalized();
    const Eigen::Vector3d cx = fwd.cross(up).normalized();
    const Eigen::Vector3d cy = (-fwd).cross(cx);
    x += "    <camera name=\"view\" pos=\"" + vec(cam) + "\" xyaxes=\"" + vec(cx) + " " + vec(cy) + "\" fovy=\"40\"/>\n";
    x += "    <site name=\"origin\" type=\"sphere\" pos=\"0 0 0\" size=\"0.025\" rgba=\"1 0.8 0 1\"/>\n";
  }
  std::string close;
  for (std::size_t i = 0; i < 5; ++i) {
    const std::string ind(4 + 2 * i, ' ');
    x += ind + "<body name=\"link" + std::to_string(i) + "\" pos=\"" + vec(p.joint_offset_m[i]) + "\">\n";
    x += ind + "  <joint name=\"j" + std::to_string(i) + "\" type=\"hinge\" axis=\"" +
         vec(p.joint_axis[i]) + "\" limited=\"false\" armature=\"" + num(p.armature_kg_m2[static_cast<int>(i)]) +
         "\" damping=\"" + num(p.damping_Nm_s_rad[static_cast<int>(i)]) + "\"/>\n";
    x += ind + "  <inertial pos=\"" + vec(p.link_com_m[i]) + "\" mass=\"" + num(p.link_mass_kg[i]) +
         "\" diaginertia=\"" + vec(p.link_inertia_kg_m2[i]) + "\"/>\n";
    // Visual geometry: a capsule to the next joint (or the hand), the chest for link 0.
    const Eigen::Vector3d to = i + 1 < 5 ? p.joint_offset_m[i + 1] : p.hand_offset_m;
    const std::string geom_attr = " contype=\"0\" conaffinity=\"0\" rgba=\"" + std::string(kColors[i]) + "\"";
    if (i == 0) {
      x += ind + "  <geom type=\"box\" pos=\"0 0.25 0\" size=\"0.09 0.2 0.16\"" + geom_attr + "/>\n";
      x += ind + "  <geom type=\"sphere\" pos=\"0 0.62 0\" size=\"0.11\"" + geom_attr + "/>\n";
      x += ind + "  <geom type=\"capsule\" fromto=\"0 0.45 0.2 0 0.05 0.2\" size=\"0.04\"" + geom_attr + "/>\n";
    } else if (to.norm() > 1e-9) {
      x += ind + "  <geom type=\"capsule\" fromto=\"0 0 0 " + vec(to) + "\" size=\"0.04\"" + geom_attr + "/>\n";
    } else {
      x += ind + "  <geom type=\"sphere\" size=\"0.055\"" + geom_attr + "/>\n";
    }
    if (i == 4) {
      x += ind + "  <site name=\"hand\" pos=\"" + vec(p.hand_offset_m) + "\" size=\"0.03\" rgba=\"0.1 0.8 0.2 1\"/>\n";
    }
    close = ind + "</body>\n" + close;
  }
  x += close;
  x += "  </worldbody>\n</mujoco>\n";
  return x;
}

std::string cart_pole_mjcf(const tasks::CartPoleParams<double>& p) {
  const double half = 0.5 * p.pole_length_m;
  const double i_com = p.pole_mass_kg * p.pole_length_m * p.pole_length_m / 12.0;
  std::string x = mjcf_opening("wii_cart_pole", "0 0 " + num(-p.gravity_m_s2));
  x += "  <worldbody>\n";
  x += "    <body name=\"cart\">\n";
  x += "      <joint name=\"slider\" type=\"slide\" axis=\"1 0 0\" limited=\"false\" damping=\"" +
       num(p.cart_friction_N_s_m + p.coupling_gain_N_s_m) + "\"/>\n";
  x += "      <inertial pos=\"0 0 0\" mass=\"" + num(p.cart_mass_kg) + "\" diaginertia=\"0.001 0.001 0.001\"/>\n";
  x += "      <geom type=\"box\" size=\"0.1 0.05 0.05\" contype=\"0\" conaffinity=\"0\"/>\n";
  x += "      <body name=\"pole\">\n";
  x += "        <joint name=\"hinge\" type=\"hinge\" axis=\"0 1 0\" limited=\"false\"/>\n";
  x += "        <inertial pos=\"0 0 " + num(half) + "\" mass=\"" + num(p.pole_mass_kg) + "\" diaginertia=\"" +
       num(i_com) + " " + num(i_com) + " 1e-6\"/>\n";
  x += "        <geom type=\"capsule\" fromto=\"0 0 0 0 0 " + num(p.pole_length_m) +
       "\" size=\"0.01\" contype=\"0\" conaffinity=\"0\"/>\n";
  x += "      </body>\n    </body>\n  </worldbody>\n</mujoco>\n";
  return x;
}

mjModel* load_mjcf(const std::string& xml, std::string& error) {
  mju_user_warning = on_warning;
  mju_user_error = on_error;
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "model.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0) {
    error = "VFS full";
    return nullptr;
  }
  const int idx = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char err[1000] = "";
  mjModel* m = mj_loadXML(name, vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (m == nullptr) { error = err; }
  return m;
}

}  // namespace iwpgpe::sim::mujoco
