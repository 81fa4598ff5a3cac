// HDF5 grasp files as qdgrasp reads them: io::read_hdf5 (Python's read_grasps) and
// io::acronym_grasp_count (a dataset's check of its runs).
//
// libhdf5 1.10.8 itself crashes on some corrupt files (README.md, session 30: a global-heap index
// read past its heap in H5HG_read, h5py crashes on the same file). qdgrasp's reader runs in a
// process of its own (common/isolated.hpp), so users get an error naming the file, but the crash
// is still reported here, where our code could be the cause. It is libhdf5's own when libhdf5
// alone fails on the same file: `libhdf5_alone_fails` reads every dataset and attribute through the C
// API in the file's native types, as any HDF5 reader does, with no qdgrasp code between. Only when
// that reads the file cleanly is a crash of our reader a finding.
#include <hdf5.h>

#include <optional>
#include <vector>

#include "fuzz_support.hpp"
#include "qdgrasp/io/acronym.hpp"

namespace {

/// Reads all of `space`'s elements of an object (`read(mem_type, buffer)`) into a buffer of the
/// right size, then gives back the variable-length memory libhdf5 allocated.
template <typename Read>
void read_all(hid_t type, hid_t space, Read&& read) {
  const hid_t mem = H5Tget_native_type(type, H5T_DIR_ASCEND);
  const hssize_t n = H5Sget_select_npoints(space);
  const std::size_t size = mem >= 0 ? H5Tget_size(mem) : 0;
  // Past 256 MB the file's sizes are corrupt; libhdf5 is not asked to fill that much.
  if (mem >= 0 && n > 0 && size > 0 && double(n) * double(size) < 256e6) {
    std::vector<unsigned char> buffer(std::size_t(n) * size);
    if (read(mem, buffer.data()) >= 0 && (H5Tdetect_class(mem, H5T_VLEN) > 0 || H5Tis_variable_str(mem) > 0)) {
      H5Dvlen_reclaim(mem, space, H5P_DEFAULT, buffer.data());
    }
  }
  if (mem >= 0) H5Tclose(mem);
}

herr_t read_attribute(hid_t owner, const char* name, const H5A_info_t*, void*) {
  const hid_t a = H5Aopen(owner, name, H5P_DEFAULT);
  if (a < 0) return 0;
  const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
  if (type >= 0 && space >= 0) read_all(type, space, [&](hid_t mem, void* buf) { return H5Aread(a, mem, buf); });
  if (space >= 0) H5Sclose(space);
  if (type >= 0) H5Tclose(type);
  H5Aclose(a);
  return 0;
}

herr_t read_object(hid_t root, const char* name, const H5O_info_t* info, void*) {
  const hid_t o = H5Oopen(root, name, H5P_DEFAULT);
  if (o < 0) return 0;
  hsize_t at = 0;
  H5Aiterate2(o, H5_INDEX_NAME, H5_ITER_NATIVE, &at, read_attribute, nullptr);
  if (info->type == H5O_TYPE_DATASET) {
    const hid_t type = H5Dget_type(o), space = H5Dget_space(o);
    if (type >= 0 && space >= 0) {
      read_all(type, space, [&](hid_t mem, void* buf) { return H5Dread(o, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf); });
    }
    if (space >= 0) H5Sclose(space);
    if (type >= 0) H5Tclose(type);
  }
  H5Oclose(o);
  return 0;
}

/// Whether libhdf5 by itself crashes, trips a sanitizer or hangs on `file` (its errors are
/// answers, not failures): every object visited, every dataset and attribute read.
bool libhdf5_alone_fails(const std::filesystem::path& file) {
  try {
    (void)qdgrasp::run_isolated(
        [&] {
          H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
          const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
          if (f >= 0) {
            H5Ovisit(f, H5_INDEX_NAME, H5_ITER_NATIVE, read_object, nullptr);
            H5Fclose(f);
          }
          return std::string("read");
        },
        qdgrasp::reader_timeout_seconds(), file.string());
    return false;
  } catch (const qdgrasp::IsolatedFailure&) {
    return true;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  const auto file = fuzz::scratch_file("grasps.h5", fuzz::as_text(data, size));
  // Asked only after a crash of ours, and once per input whichever reader crashed.
  std::optional<bool> alone;
  const auto third_party = [&] { return alone ? *alone : *(alone = libhdf5_alone_fails(file)); };
  fuzz::expect_clear_errors([&] { (void)io::read_hdf5(file); }, third_party);
  fuzz::expect_clear_errors([&] { (void)io::acronym_grasp_count(file); }, third_party);
  return 0;
}
