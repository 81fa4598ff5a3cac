// ACRONYM-compatible HDF5 writer (include/qdgrasp/io/acronym.hpp), HDF5 C++ API.
#include "qdgrasp/io/acronym.hpp"
#include "qdgrasp/io/atomic_write.hpp"

#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <limits>
#include <map>

#include "qdgrasp/common/isolated.hpp"
#include "qdgrasp/version.hpp"

namespace qdgrasp::io {

using geometry::Isometry3;

namespace {

constexpr int kGzipLevel = 4;

H5::StrType utf8_string() {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  return type;
}

void write_string(H5::Group& group, const std::string& name, const std::string& value) {
  const H5::StrType type = utf8_string();
  H5::DataSet ds = group.createDataSet(name, type, H5::DataSpace(H5S_SCALAR));
  ds.write(value, type);
}

void write_strings(H5::Group& group, const std::string& name, const std::vector<std::string>& values) {
  const H5::StrType type = utf8_string();
  const hsize_t n = values.size();
  H5::DataSet ds = group.createDataSet(name, type, H5::DataSpace(1, &n));
  std::vector<const char*> pointers;
  for (const auto& v : values) pointers.push_back(v.c_str());
  if (n > 0) ds.write(pointers.data(), type);
}

void write_scalar(H5::Group& group, const std::string& name, double value) {
  H5::DataSet ds = group.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR));
  ds.write(&value, H5::PredType::NATIVE_DOUBLE);
}

/// A row-major array of `dims`, chunked along the first (record) axis and gzip-compressed.
template <typename T>
void write_array(H5::Group& group, const std::string& name, const std::vector<hsize_t>& dims, const std::vector<T>& data,
                 const H5::PredType& type) {
  std::vector<hsize_t> max = dims;
  max[0] = H5S_UNLIMITED;
  std::vector<hsize_t> chunk = dims;
  chunk[0] = std::clamp<hsize_t>(dims[0], 1, 4096);
  for (std::size_t i = 1; i < chunk.size(); ++i) chunk[i] = std::max<hsize_t>(chunk[i], 1);
  H5::DSetCreatPropList props;
  props.setChunk(int(chunk.size()), chunk.data());
  props.setDeflate(kGzipLevel);
  H5::DataSet ds = group.createDataSet(name, type, H5::DataSpace(int(dims.size()), dims.data(), max.data()), props);
  if (!data.empty()) ds.write(data.data(), type);
  // The chunks are compressed when the dataset closes: closed here, where an error throws, not
  // in the destructor, which only prints.
  ds.close();
}

/// A new HDF5 file built in memory (the core driver, no backing store) and written out whole by
/// finish_h5. libhdf5 writing to disk itself handles a full disk badly: a failed close in a
/// destructor only prints, the default "weak" close then returns success on a truncated file,
/// and the library crashes at exit on the object it could not close. In memory nothing fails
/// for want of space, and the one write to disk is write_file_atomically's, whose errors are
/// plain and leave the previous file in place.
H5::H5File create_h5(const std::filesystem::path& file) {
  H5::FileAccPropList access;
  access.setCore(std::size_t(1) << 20, false);
  return H5::H5File(file.string(), H5F_ACC_TRUNC, H5::FileCreatPropList::DEFAULT, access);
}

/// The file's image, closed, then written to `file` through a rename.
void finish_h5(H5::H5File& h5, const std::filesystem::path& file) {
  const hid_t id = h5.getId();
  // Objects still open (groups) keep dirty metadata in the cache until flushed.
  if (H5Fflush(id, H5F_SCOPE_GLOBAL) < 0) throw H5::FileIException("H5Fflush", "cannot flush the file's image");
  const ssize_t size = H5Fget_file_image(id, nullptr, 0);
  if (size < 0) throw H5::FileIException("H5Fget_file_image", "cannot take the file's image");
  std::string image(std::size_t(size), '\0');
  if (H5Fget_file_image(id, image.data(), image.size()) != size) {
    throw H5::FileIException("H5Fget_file_image", "cannot take the file's image");
  }
  h5.close();
  write_file_atomically(file, image);
}

void write_vector(H5::Group& group, const std::string& name, const Eigen::VectorXd& v) {
  const hsize_t n = hsize_t(v.size());
  H5::DataSet ds = group.createDataSet(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, &n));
  if (n > 0) ds.write(v.data(), H5::PredType::NATIVE_DOUBLE);
}

void attribute(H5::H5File& file, const std::string& name, const std::string& value) {
  const H5::StrType type = utf8_string();
  H5::Attribute a = file.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
  a.write(type, value);
}

}  // namespace

Eigen::Matrix3d export_rotation(const gripper::Gripper& gripper) {
  const auto& d = gripper.description;
  if (!(d.max_opening > 0.0) || d.actuated_joints.empty()) return Eigen::Matrix3d::Identity();
  // The closing axis: the first actuated prismatic joint's axis, in the base frame at q = 0.
  for (const auto& a : d.actuated_joints) {
    const int j = gripper.hand.joint_index(a.name);
    const auto& joint = gripper.hand.joints[std::size_t(j)];
    if (joint.type != gripper::JointType::Prismatic) continue;
    const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(Eigen::Index(gripper.hand.dof()));
    const auto poses = gripper.hand.forward_kinematics(Isometry3::Identity(), q0);
    const Eigen::Vector3d closing = (poses[std::size_t(joint.parent_link)].rotation() * joint.origin.rotation() * joint.axis).normalized();
    const Eigen::Vector3d approach = d.approach_axis.normalized();
    Eigen::Matrix3d r;
    r.col(0) = (closing - closing.dot(approach) * approach).normalized();
    r.col(2) = approach;
    r.col(1) = r.col(2).cross(r.col(0));
    return r;
  }
  return Eigen::Matrix3d::Identity();
}

std::string export_frame_description(const gripper::Gripper& gripper) {
  if (!export_rotation(gripper).isIdentity(0.0)) {
    return "ACRONYM gripper frame: origin at the hand base (URDF link '" + gripper.description.base_link +
           "'), +z the approach direction, fingers closing along +-x";
  }
  return "the hand's base frame: URDF link '" + gripper.description.base_link + "' (approach axis (" +
         std::to_string(gripper.description.approach_axis.x()) + ", " +
         std::to_string(gripper.description.approach_axis.y()) + ", " +
         std::to_string(gripper.description.approach_axis.z()) + "))";
}

namespace {

/// The datasets under a group, by path relative to it ("qualities/bullet/fitness").
void list_datasets(const H5::Group& group, const std::string& prefix, std::vector<std::string>& out) {
  for (hsize_t i = 0; i < group.getNumObjs(); ++i) {
    const std::string name = group.getObjnameByIdx(i);
    const H5G_obj_t type = group.getObjTypeByIdx(i);
    if (type == H5G_GROUP) list_datasets(group.openGroup(name), prefix + name + "/", out);
    else if (type == H5G_DATASET) out.push_back(prefix + name);
  }
}

std::vector<hsize_t> dims_of(const H5::DataSet& ds) {
  const H5::DataSpace space = ds.getSpace();
  std::vector<hsize_t> dims(std::size_t(std::max(space.getSimpleExtentNdims(), 0)));
  if (!dims.empty()) space.getSimpleExtentDims(dims.data());
  return dims;
}

/// The number of elements of an array of `dims`, refused (naming `what`) when the product does
/// not fit: a corrupt file's dims must not wrap around to a small buffer that libhdf5 then
/// writes the whole array into (tests/fuzz, session 28).
std::size_t element_count(const std::vector<hsize_t>& dims, const std::string& what) {
  constexpr std::size_t kMax = std::numeric_limits<std::size_t>::max() / 64;
  std::size_t n = 1;
  for (const hsize_t d : dims) {
    QDGRASP_THROW_UNLESS(d == 0 || n <= kMax / d, what, ": dimensions too large to read");
    n *= std::size_t(d);
  }
  return n;
}

/// Whether an attribute or dataset holds exactly one value: H5Cpp's read into a std::string
/// writes one value and, for a variable-length string, reads one pointer, so a null dataspace
/// (no value: an uninitialised pointer) or an array (a write past that pointer) must not get
/// there.
bool is_scalar(const H5::DataSpace& space) { return space.getSimpleExtentType() == H5S_SCALAR; }

std::vector<std::string> read_strings(const H5::DataSet& ds) {
  const auto dims = dims_of(ds);
  // Every element, whatever the rank: a 2-D string array read into dims[0] pointers overflowed
  // (qdgrasp_fuzz_hdf5, session 28; regressions/hdf5/strings_2d.h5).
  const std::size_t n = dims.empty() ? 0 : element_count(dims, ds.getObjName());
  std::vector<char*> raw(n, nullptr);
  const H5::StrType type = utf8_string();
  if (n > 0) ds.read(raw.data(), type);
  std::vector<std::string> out;
  for (char* p : raw) out.emplace_back(p ? p : "");
  if (n > 0) H5::DataSet::vlenReclaim(raw.data(), type, ds.getSpace());
  return out;
}

/// A group, created with its parents when missing.
H5::Group group_at(H5::Group root, const std::string& path) {
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = path.find('/', start);
    if (slash == std::string::npos) return root;
    const std::string name = path.substr(start, slash - start);
    root = root.nameExists(name) ? root.openGroup(name) : root.createGroup(name);
    start = slash + 1;
  }
}

std::size_t acronym_grasp_count_here(const std::filesystem::path& file) {
  try {
    H5::Exception::dontPrint();
    H5::H5File h5(file.string(), H5F_ACC_RDONLY);
    const auto dims = dims_of(h5.openDataSet("grasps/transforms"));
    QDGRASP_THROW_UNLESS(!dims.empty(), file.string(), ": /grasps/transforms is a scalar");
    return std::size_t(dims[0]);
  } catch (const H5::Exception& e) {
    throw Error(file.string() + ": not a readable ACRONYM file (" + e.getFuncName() + ": " + e.getDetailMsg() + ")");
  }
}

}  // namespace

std::size_t acronym_grasp_count(const std::filesystem::path& file) {
  // In a reader process with a time limit, as read_hdf5 (below): a corrupt file must not hang a
  // dataset's check of its runs.
  return std::stoull(run_isolated([&] { return std::to_string(acronym_grasp_count_here(file)); },
                                  reader_timeout_seconds(), file.string()));
}

namespace {

// Hdf5Contents as bytes, from the reader process to its parent.
void put_u64(std::string& out, std::uint64_t v) { out.append(reinterpret_cast<const char*>(&v), sizeof v); }
void put_text(std::string& out, const std::string& s) {
  put_u64(out, s.size());
  out.append(s);
}
std::uint64_t take_u64(const std::string& in, std::size_t& at) {
  QDGRASP_THROW_UNLESS(at + 8 <= in.size(), "HDF5 reader: truncated answer");
  std::uint64_t v;
  std::memcpy(&v, in.data() + at, 8);
  at += 8;
  return v;
}
std::string take_text(const std::string& in, std::size_t& at) {
  const std::uint64_t n = take_u64(in, at);
  QDGRASP_THROW_UNLESS(at + n <= in.size(), "HDF5 reader: truncated answer");
  std::string s = in.substr(at, n);
  at += n;
  return s;
}

std::string serialise(const Hdf5Contents& c) {
  std::string out;
  put_u64(out, c.arrays.size());
  for (const auto& a : c.arrays) {
    put_text(out, a.path);
    put_u64(out, std::uint64_t(a.kind));
    put_u64(out, a.dims.size());
    for (const auto d : a.dims) put_u64(out, d);
    put_text(out, std::string(reinterpret_cast<const char*>(a.floats.data()), a.floats.size() * sizeof(double)));
    put_text(out, std::string(reinterpret_cast<const char*>(a.integers.data()), a.integers.size() * sizeof(std::int64_t)));
    put_u64(out, a.strings.size());
    for (const auto& s : a.strings) put_text(out, s);
  }
  put_u64(out, c.attributes.size());
  for (const auto& [k, v] : c.attributes) {
    put_text(out, k);
    put_text(out, v);
  }
  return out;
}

Hdf5Contents deserialise(const std::string& in) {
  Hdf5Contents c;
  std::size_t at = 0;
  for (std::uint64_t n = take_u64(in, at), i = 0; i < n; ++i) {
    Hdf5Array a;
    a.path = take_text(in, at);
    a.kind = Hdf5Array::Kind(take_u64(in, at));
    for (std::uint64_t r = take_u64(in, at), k = 0; k < r; ++k) a.dims.push_back(std::size_t(take_u64(in, at)));
    const std::string f = take_text(in, at), g = take_text(in, at);
    a.floats.resize(f.size() / sizeof(double));
    if (!a.floats.empty()) std::memcpy(a.floats.data(), f.data(), a.floats.size() * sizeof(double));
    a.integers.resize(g.size() / sizeof(std::int64_t));
    if (!a.integers.empty()) std::memcpy(a.integers.data(), g.data(), a.integers.size() * sizeof(std::int64_t));
    for (std::uint64_t s = take_u64(in, at), k = 0; k < s; ++k) a.strings.push_back(take_text(in, at));
    c.arrays.push_back(std::move(a));
  }
  for (std::uint64_t n = take_u64(in, at), i = 0; i < n; ++i) {
    std::string k = take_text(in, at);
    c.attributes.emplace_back(std::move(k), take_text(in, at));
  }
  return c;
}

Hdf5Contents read_hdf5_here(const std::filesystem::path& file) {
  Hdf5Contents out;
  try {
    H5::Exception::dontPrint();
    H5::H5File h5(file.string(), H5F_ACC_RDONLY);
    std::vector<std::string> paths;
    list_datasets(h5, "", paths);
    for (const auto& path : paths) {
      const H5::DataSet ds = h5.openDataSet(path);
      Hdf5Array a;
      a.path = path;
      const auto dims = dims_of(ds);
      for (const hsize_t d : dims) a.dims.push_back(std::size_t(d));
      const std::size_t n = element_count(dims, file.string() + ": /" + path);
      const H5T_class_t type = ds.getTypeClass();
      if (type == H5T_STRING) {
        a.kind = Hdf5Array::Kind::String;
        if (dims.empty()) {
          if (is_scalar(ds.getSpace())) {  // else a null dataspace: no value
            std::string value;
            ds.read(value, ds.getStrType());
            a.strings.push_back(value);
          }
        } else {
          a.strings = read_strings(ds);
        }
      } else if (type == H5T_INTEGER) {
        a.kind = Hdf5Array::Kind::Integer;
        a.integers.resize(n);
        if (n > 0) ds.read(a.integers.data(), H5::PredType::NATIVE_INT64);
      } else if (type == H5T_FLOAT) {
        a.floats.resize(n);
        if (n > 0) ds.read(a.floats.data(), H5::PredType::NATIVE_DOUBLE);
      } else {
        continue;  // compound or opaque types: none in qdgrasp's files
      }
      out.arrays.push_back(std::move(a));
    }
    for (int i = 0; i < h5.getNumAttrs(); ++i) {
      const H5::Attribute attr = h5.openAttribute(unsigned(i));
      // qdgrasp writes scalar string attributes; arrays of strings are not read (is_scalar).
      if (attr.getTypeClass() != H5T_STRING || !is_scalar(attr.getSpace())) continue;
      std::string value;
      attr.read(attr.getStrType(), value);
      out.attributes.emplace_back(attr.getName(), value);
    }
  } catch (const H5::Exception& e) {
    throw Error(file.string() + ": not a readable HDF5 file (" + e.getFuncName() + ": " + e.getDetailMsg() + ")");
  }
  return out;
}

}  // namespace

Hdf5Contents read_hdf5(const std::filesystem::path& file) {
  std::error_code ec;
  QDGRASP_THROW_UNLESS(std::filesystem::is_regular_file(file, ec), file.string(), ": no such file");
  // libhdf5 1.10 loops forever on some corrupt files (tests/fuzz): read in a reader process of
  // its own with a time limit (common/isolated.hpp), as meshes are.
  return deserialise(run_isolated([&] { return serialise(read_hdf5_here(file)); },
                                  reader_timeout_seconds(), file.string()));
}

void merge_acronym(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs,
                   const std::vector<std::string>& names, const std::string& object_file) {
  QDGRASP_THROW_UNLESS(!inputs.empty() && inputs.size() == names.size(), out.string(), ": merge needs inputs, one name each");
  try {
    H5::Exception::dontPrint();
    std::vector<H5::H5File> in;
    for (const auto& f : inputs) in.emplace_back(f.string(), H5F_ACC_RDONLY);
    std::vector<std::string> datasets;
    list_datasets(in[0].openGroup("grasps"), "", datasets);
    std::vector<hsize_t> rows(in.size(), 0);
    for (std::size_t k = 0; k < in.size(); ++k) {
      std::vector<std::string> mine;
      list_datasets(in[k].openGroup("grasps"), "", mine);
      QDGRASP_THROW_UNLESS(mine == datasets, inputs[k].string(), ": its /grasps datasets differ from ",
                           inputs[0].string(), "'s (another configuration?)");
      rows[k] = dims_of(in[k].openDataSet("grasps/transforms")).at(0);
    }
    hsize_t total = 0;
    for (const hsize_t r : rows) total += r;

    H5::H5File h5 = create_h5(out);
    H5::Group grasps = h5.createGroup("grasps");
    for (const auto& path : datasets) {
      H5::Group parent = group_at(grasps, path);
      const std::string leaf = path.substr(path.rfind('/') == std::string::npos ? 0 : path.rfind('/') + 1);
      if (path == "joint_names") {
        const auto first = read_strings(in[0].openDataSet("grasps/joint_names"));
        for (std::size_t k = 1; k < in.size(); ++k) {
          QDGRASP_THROW_UNLESS(read_strings(in[k].openDataSet("grasps/joint_names")) == first, inputs[k].string(),
                               ": /grasps/joint_names differ from ", inputs[0].string(), "'s (another hand?)");
        }
        write_strings(parent, leaf, first);
        continue;
      }
      // The widest row among the inputs (genomes of different priors differ in width).
      std::vector<hsize_t> dims;
      for (std::size_t k = 0; k < in.size(); ++k) {
        const auto d = dims_of(in[k].openDataSet("grasps/" + path));
        QDGRASP_THROW_UNLESS(!d.empty() && d[0] == rows[k], inputs[k].string(), ": /grasps/", path, " has ",
                             d.empty() ? 0 : d[0], " rows, /grasps/transforms ", rows[k]);
        if (dims.empty()) dims = d;
        QDGRASP_THROW_UNLESS(d.size() == dims.size(), inputs[k].string(), ": /grasps/", path, " has another rank");
        for (std::size_t i = 1; i < d.size(); ++i) dims[i] = std::max(dims[i], d[i]);
      }
      dims[0] = total;
      hsize_t width = 1;
      for (std::size_t i = 1; i < dims.size(); ++i) width *= dims[i];
      const bool floating = in[0].openDataSet("grasps/" + path).getTypeClass() == H5T_FLOAT;
      std::vector<double> doubles;
      std::vector<std::int64_t> ints;
      for (std::size_t k = 0; k < in.size(); ++k) {
        const H5::DataSet ds = in[k].openDataSet("grasps/" + path);
        const auto d = dims_of(ds);
        const std::string what = inputs[k].string() + ": /grasps/" + path;
        const hsize_t w = element_count({d.begin() + 1, d.end()}, what);  // one row's elements
        const std::size_t all = element_count(d, what);
        QDGRASP_THROW_UNLESS(floating || w == width, inputs[k].string(), ": /grasps/", path,
                             " is narrower than the other inputs' and not a float dataset to pad");
        QDGRASP_THROW_UNLESS(d.size() <= 2 || w == width, inputs[k].string(), ": /grasps/", path,
                             " differs in shape from the other inputs'");
        if (floating) {
          std::vector<double> v(all);
          if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
          for (hsize_t r = 0; r < rows[k]; ++r) {
            doubles.insert(doubles.end(), v.begin() + std::ptrdiff_t(r * w), v.begin() + std::ptrdiff_t((r + 1) * w));
            doubles.insert(doubles.end(), width - w, std::numeric_limits<double>::quiet_NaN());
          }
        } else {
          std::vector<std::int64_t> v(all);
          if (!v.empty()) ds.read(v.data(), H5::PredType::NATIVE_INT64);
          ints.insert(ints.end(), v.begin(), v.end());
        }
      }
      if (floating) write_array(parent, leaf, dims, doubles, H5::PredType::NATIVE_DOUBLE);
      else write_array(parent, leaf, dims, ints, H5::PredType::NATIVE_INT64);
    }
    std::vector<std::int64_t> source;
    for (std::size_t k = 0; k < in.size(); ++k) source.insert(source.end(), rows[k], std::int64_t(k));
    H5::Group qd = grasps.nameExists("qd") ? grasps.openGroup("qd") : grasps.createGroup("qd");
    write_array(qd, "source", {total}, source, H5::PredType::NATIVE_INT64);
    write_strings(h5, "sources", names);
    // /object and /gripper as the first input has them, the mesh path as the merged view's.
    for (const char* g : {"object", "gripper"}) {
      QDGRASP_THROW_UNLESS(H5Ocopy(in[0].getId(), g, h5.getId(), g, H5P_DEFAULT, H5P_DEFAULT) >= 0,
                           inputs[0].string(), ": cannot copy /", g);
    }
    H5::Group obj = h5.openGroup("object");
    obj.unlink("file");
    write_string(obj, "file", object_file);
    for (int a = 0; a < in[0].getNumAttrs(); ++a) {
      const H5::Attribute attr = in[0].openAttribute(unsigned(a));
      const std::string name = attr.getName();
      if (name == "seed" || name == "config" || attr.getTypeClass() != H5T_STRING || !is_scalar(attr.getSpace())) continue;
      std::string value;
      attr.read(attr.getStrType(), value);
      attribute(h5, name, value);
    }
    attribute(h5, "merged", "qdgrasp dataset: " + std::to_string(in.size()) + " runs in one file, /sources names "
                            "them and /grasps/qd/source gives each grasp's");
    // Through a temporary file named by the process: two processes merging one dataset at once
    // never write one temporary file.
    finish_h5(h5, out);
  } catch (const H5::Exception& e) {
    throw Error(out.string() + ": HDF5 error in " + e.getFuncName() + ": " + e.getDetailMsg());
  }
}

void write_acronym(const std::filesystem::path& file, std::span<const pipeline::GraspRecord> records,
                   const gripper::Gripper& gripper, const geometry::ObjectModel& object, const AcronymInfo& info) {
  QDGRASP_THROW_UNLESS(!std::filesystem::path(info.object_file).is_absolute(), file.string(),
                       ": /object/file must be relative to a mesh root, got '", info.object_file, "'");
  const Eigen::Matrix3d to_export = export_rotation(gripper);
  std::vector<std::string> joint_names;
  for (const auto& j : gripper.hand.joints) {
    if (j.movable()) joint_names.push_back(j.name);
  }
  const hsize_t n = records.size(), nj = joint_names.size();
  const hsize_t ng = records.empty() ? 0 : hsize_t(records.front().genome.size());
  std::vector<double> transforms, fitness, robustness, configurations, pregrasp, descriptor, genome;
  std::vector<std::int64_t> labels, ids, generations;
  transforms.reserve(n * 16);
  for (const auto& r : records) {
    Isometry3 t = object.convert(r.result.base_pose, geometry::Frame::Com, geometry::Frame::Mesh);
    t.linear() = t.linear() * to_export;
    const Eigen::Matrix4d m = t.matrix();
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 4; ++k) transforms.push_back(m(i, k));  // row-major
    }
    labels.push_back(r.result.success ? 1 : 0);
    fitness.push_back(double(r.result.fitness));
    robustness.push_back(r.result.dr_trials > 0 ? r.result.eta_sim2real() : std::numeric_limits<double>::quiet_NaN());
    QDGRASP_THROW_UNLESS(hsize_t(r.result.joints_after.size()) == nj && hsize_t(r.genome.size()) == ng, file.string(),
                         ": record ", r.id, " has ", r.result.joints_after.size(), " joints and ", r.genome.size(),
                         " genes, expected ", nj, " and ", ng);
    configurations.insert(configurations.end(), r.result.joints_after.data(), r.result.joints_after.data() + nj);
    pregrasp.insert(pregrasp.end(), r.result.joints_before.data(), r.result.joints_before.data() + nj);
    descriptor.insert(descriptor.end(), r.result.descriptor.data(), r.result.descriptor.data() + 3);
    genome.insert(genome.end(), r.genome.data(), r.genome.data() + ng);
    ids.push_back(std::int64_t(r.id));
    generations.push_back(std::int64_t(r.generation));
  }
  try {
    H5::Exception::dontPrint();
    H5::H5File h5 = create_h5(file);
    H5::Group grasps = h5.createGroup("grasps");
    write_array(grasps, "transforms", {n, 4, 4}, transforms, H5::PredType::NATIVE_DOUBLE);
    H5::Group qualities = grasps.createGroup("qualities");
    H5::Group flex = qualities.createGroup("flex");
    write_array(flex, "object_in_gripper", {n}, labels, H5::PredType::NATIVE_INT64);
    H5::Group primary = qualities.createGroup(info.engine);
    write_array(primary, "object_in_gripper", {n}, labels, H5::PredType::NATIVE_INT64);
    write_array(primary, "fitness", {n}, fitness, H5::PredType::NATIVE_DOUBLE);
    write_array(primary, "robustness", {n}, robustness, H5::PredType::NATIVE_DOUBLE);
    // Cross-checks (`--engine both`): the other engine's verdict on each success of the primary;
    // label -1 and fitness NaN where it was not asked (the primary found no success).
    for (std::size_t e = 0; e < info.cross_engines.size(); ++e) {
      std::vector<std::int64_t> other_labels;
      std::vector<double> other_fitness;
      for (const auto& r : records) {
        const auto it = std::find_if(r.result.cross_checks.begin(), r.result.cross_checks.end(),
                                     [&](const eval::EngineVerdict& v) { return v.engine == info.cross_engines[e]; });
        const bool asked = it != r.result.cross_checks.end();
        other_labels.push_back(asked ? (it->success ? 1 : 0) : -1);
        other_fitness.push_back(asked ? double(it->fitness) : std::numeric_limits<double>::quiet_NaN());
      }
      H5::Group other = qualities.createGroup(info.cross_engines[e]);
      write_array(other, "object_in_gripper", {n}, other_labels, H5::PredType::NATIVE_INT64);
      write_array(other, "fitness", {n}, other_fitness, H5::PredType::NATIVE_DOUBLE);
    }
    write_strings(grasps, "joint_names", joint_names);
    write_array(grasps, "configurations", {n, nj}, configurations, H5::PredType::NATIVE_DOUBLE);
    write_array(grasps, "pregrasp_configurations", {n, nj}, pregrasp, H5::PredType::NATIVE_DOUBLE);
    H5::Group qd = grasps.createGroup("qd");
    write_array(qd, "descriptor", {n, 3}, descriptor, H5::PredType::NATIVE_DOUBLE);
    write_array(qd, "genome", {n, ng}, genome, H5::PredType::NATIVE_DOUBLE);
    write_array(qd, "id", {n}, ids, H5::PredType::NATIVE_INT64);
    write_array(qd, "generation", {n}, generations, H5::PredType::NATIVE_INT64);

    H5::Group obj = h5.createGroup("object");
    write_string(obj, "file", info.object_file);
    write_scalar(obj, "scale", info.object_scale);
    write_scalar(obj, "mass", object.mass);
    write_scalar(obj, "friction", info.object_friction);
    write_vector(obj, "com", object.com_in_mesh);
    H5::Group grip = h5.createGroup("gripper");
    write_string(grip, "type", info.gripper_type);
    write_vector(grip, "configuration", gripper.open_configuration());

    attribute(h5, "format", "acronym");
    attribute(h5, "format_version", "1");
    attribute(h5, "generator", "qdgrasp");
    attribute(h5, "generator_version", std::to_string(kVersionMajor) + "." + std::to_string(kVersionMinor) + "." +
                                           std::to_string(kVersionPatch));
    attribute(h5, "seed", std::to_string(info.seed));
    attribute(h5, "units", "m");
    attribute(h5, "gripper_frame", export_frame_description(gripper));
    attribute(h5, "transforms_frame", "T_object<-gripper: the gripper frame in the object's mesh-file frame");
    attribute(h5, "config", info.config_text);
    finish_h5(h5, file);
  } catch (const H5::Exception& e) {
    throw Error(file.string() + ": HDF5 error in " + e.getFuncName() + ": " + e.getDetailMsg());
  }
}

}  // namespace qdgrasp::io
