// HDF5 grasp files as qdgrasp reads them: io::read_hdf5 (Python's read_grasps) and
// io::acronym_grasp_count (a dataset's check of its runs).
#include "fuzz_support.hpp"
#include "qdgrasp/io/acronym.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  const auto file = fuzz::scratch_file("grasps.h5", fuzz::as_text(data, size));
  fuzz::expect_clear_errors([&] { (void)io::read_hdf5(file); });
  fuzz::expect_clear_errors([&] { (void)io::acronym_grasp_count(file); });
  return 0;
}
