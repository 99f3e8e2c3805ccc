// ExportAcronym: the ACRONYM / GraspGen HDF5 layout (exports.h) through HDF5's C API. Datasets are
// written without object time stamps (H5Pset_obj_track_times off), so the same database gives the
// same bytes. Strings are variable-length UTF-8 (h5py reads them as bytes; `.decode()` as ACRONYM's
// loader does for object/file).
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/version.h"
#include "interop/export_internal.h"
#include "interop/exports.h"

#ifdef BIGRASP_HAVE_HDF5
#include <hdf5.h>
#endif

namespace bigrasp::interop {

#ifdef BIGRASP_HAVE_HDF5
namespace {

// One HDF5 id closed by its function on scope exit.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

class H5Writer {
 public:
  explicit H5Writer(const std::string& path) : path_(path), file_(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose) {
    if (!file_.ok()) Fail("write hdf5 '", path, "': cannot create the file");
  }
  void Check(herr_t rc, const std::string& what) const {
    if (rc < 0) Fail("write hdf5 '", path_, "': ", what, " failed (disk full?)");
  }
  // A dataset of `dims` (row-major) at `name` ("a/b/c": intermediate groups created).
  void Write(const std::string& name, hid_t mem_type, hid_t file_type, const std::vector<hsize_t>& dims, const void* data) {
    Id space(dims.empty() ? H5Screate(H5S_SCALAR) : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
             H5Sclose);
    Id lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(lcpl.get(), 1);
    Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(dcpl.get(), 0);
    Id set(H5Dcreate2(file_.get(), name.c_str(), file_type, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) Fail("write hdf5 '", path_, "': cannot create dataset '", name, "'");
    bool empty = false;
    for (hsize_t d : dims) empty = empty || d == 0;
    if (!empty) Check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing '" + name + "'");
  }
  void F64(const std::string& name, const std::vector<double>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, dims, v.data());
  }
  void F32(const std::string& name, const std::vector<float>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_NATIVE_FLOAT, H5T_IEEE_F32LE, dims, v.data());
  }
  void I64(const std::string& name, const std::vector<int64_t>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_NATIVE_INT64, H5T_STD_I64LE, dims, v.data());
  }
  void U8(const std::string& name, const std::vector<uint8_t>& v, std::vector<hsize_t> dims) {
    Write(name, H5T_NATIVE_UINT8, H5T_STD_U8LE, dims, v.data());
  }
  void Strings(const std::string& name, const std::vector<std::string>& v, bool scalar = false) {
    Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    std::vector<const char*> ptrs;
    for (const std::string& s : v) ptrs.push_back(s.c_str());
    Write(name, type.get(), type.get(), scalar ? std::vector<hsize_t>{} : std::vector<hsize_t>{v.size()}, ptrs.data());
  }
  void Attribute(const std::string& key, const std::string& value) {
    Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    Id space(H5Screate(H5S_SCALAR), H5Sclose);
    Id attr(H5Acreate2(file_.get(), key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    const char* p = value.c_str();
    Check(attr.ok() ? H5Awrite(attr.get(), type.get(), &p) : -1, "attribute '" + key + "'");
  }
  void Close() { Check(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "flush"); }

 private:
  std::string path_;
  Id file_;
};

}  // namespace
#endif

std::vector<ExportedFile> ExportAcronym(const db::GraspDb& db, const std::string& dir, const ExportOptions& o) {
#ifndef BIGRASP_HAVE_HDF5
  (void)dir;
  (void)o;
  Fail("export grasp db '", db.path(), "': --format acronym needs HDF5: this bigrasp was built without libhdf5-dev "
       "(scripts/setup.sh installs it)");
#else
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // our own one-line errors instead of HDF5's stack dumps
  std::vector<ExportedFile> files;
  for (detail::ObjectColumns& oc : detail::ReadObjects(db, o, dir)) {
    const db::GraspColumns& c = oc.columns;
    const hsize_t n = static_cast<hsize_t>(c.n), m = c.contact_grasp.size(), nj = c.joint_names.size();
    const std::string path = (std::filesystem::path(dir) / (oc.stem + ".h5")).string();
    H5Writer w(path);
    w.Attribute("created_by", "bigrasp " + Version() + " (" + GitSha() + ")");
    w.Attribute("frames",
                "metres; transforms are X_O*: the frame in the object frame O (object/file scaled by object/scale). "
                "transforms = transforms_left = the left grasp frame L (z = approach), transforms_right = R, "
                "center_of_arms = C");
    w.Attribute("physics_protocol", o.protocol);
    w.F64("grasps/transforms", c.X_OL, {n, 4, 4});
    w.F64("grasps/transforms_left", c.X_OL, {n, 4, 4});
    w.F64("grasps/transforms_right", c.X_OR, {n, 4, 4});
    w.F64("grasps/center_of_arms", c.X_OC, {n, 4, 4});
    std::vector<int64_t> success(c.holds.begin(), c.holds.end());
    w.I64("grasps/qualities/flex/object_in_gripper", success, {n});
    w.F64("grasps/qualities/epsilon", c.epsilon, {n});
    w.F64("grasps/qualities/manip_left", c.manip_left, {n});
    w.F64("grasps/qualities/manip_right", c.manip_right, {n});
    w.F64("grasps/qualities/cluster_volume", c.cluster_volume, {n});
    w.F64("grasps/qualities/physics/slip_m", c.slip_m, {n});
    w.F64("grasps/qualities/physics/slip_rad", c.slip_rad, {n});
    w.F64("grasps/joints", c.joints, {n, nj});
    w.Strings("grasps/joint_names", c.joint_names);
    w.I64("grasps/ids", c.id, {n});
    w.I64("grasps/attempts", c.attempt, {n});
    w.I64("grasps/contacts/grasp", c.contact_grasp, {m});
    w.U8("grasps/contacts/hand", c.contact_hand, {m});
    w.I64("grasps/contacts/link", std::vector<int64_t>(c.contact_link.begin(), c.contact_link.end()), {m});
    w.Strings("grasps/contacts/links", c.contact_links);
    w.F32("grasps/contacts/points", c.contact_p_O, {m, 3});
    w.F32("grasps/contacts/normals", c.contact_n_O, {m, 3});
    w.Strings("object/file", {oc.object.mesh_path}, true);
    w.F64("object/scale", {oc.object.scale}, {});
    w.Strings("object/name", {oc.object.name}, true);
    w.Strings("object/mesh_sha256", {oc.object.mesh_sha256}, true);
    w.F64("object/com", {oc.object.p_OM_O.x(), oc.object.p_OM_O.y(), oc.object.p_OM_O.z()}, {3});
    w.Close();
    files.push_back({oc.object.name, path, c.n});
  }
  return files;
#endif
}

}  // namespace bigrasp::interop
