// lab_tests/run_state.cpp — see run_state.hpp. Layout: a 8-byte tag "ARNRUN04" then the
// fields in declaration order through io/binary_archive.hpp.
#include "arenite/lab_tests/run_state.hpp"

#include <fmt/format.h>

#include <cstring>

#include "arenite/io/binary_archive.hpp"
#include "arenite/io/errors.hpp"

namespace arenite::lab_tests {
namespace {

// 02: the compression test records whether its bonds were removed (skeleton check)
// 03: and how far into the current record interval it is (checkpoints between records)
// 04: the lab-test protocol: test.type, then the test's own state as bytes (any test)
constexpr char kTag[8] = {'A', 'R', 'N', 'R', 'U', 'N', '0', '4'};
constexpr char kTagBeforeProtocol[8] = {'A', 'R', 'N', 'R', 'U', 'N', '0', '3'};

template <class Ar>
void visit(Ar& ar, report::PvdEntry& e) {
  ar(e.time);
  ar(e.part);
  ar(e.file);
}
template <class Ar>
void visit_entries(Ar& ar, std::vector<report::PvdEntry>& v) {
  std::uint64_t n = v.size();
  ar(n);
  if constexpr (Ar::reading) {
    ar.check_count(n, 20);
    v.resize(n);
  }
  for (auto& e : v) visit(ar, e);
}
template <class Ar>
void visit(Ar& ar, RunState& r) {
  ar(r.test_type);
  ar(r.test_state);
  ar(r.specimen_porosity);
  ar(r.specimen_coordination_number);
  ar(r.specimen_radius_ratio);
  ar(r.specimen_notes);
  ar(r.specimen_source);
  ar(r.next_vtk_loading_measure);
  visit_entries(ar, r.vtk.grains);
  visit_entries(ar, r.vtk.bonds);
  visit_entries(ar, r.vtk.cracks);
  visit_entries(ar, r.vtk.walls);
  ar(r.vtk.frame);
  ar(r.steps_at_test_start);
  ar(r.checkpoint_interval_steps);
  ar(r.next_checkpoint_step);
}

}  // namespace

std::vector<unsigned char> encode_run_state(const RunState& state) {
  io::ArchiveWriter w;
  w.raw(kTag, sizeof kTag);
  RunState copy = state;  // the visitor takes non-const references (one code path both ways)
  visit(w, copy);
  return std::move(w.bytes);
}

RunState decode_run_state(const std::vector<unsigned char>& bytes, const std::string& source_name) {
  const std::string what = source_name + ": lab-test state";
  if (bytes.size() >= sizeof kTag &&
      std::memcmp(bytes.data(), kTagBeforeProtocol, sizeof kTagBeforeProtocol) == 0) {
    throw InputError(fmt::format(
        "{} was written by an arenite before the lab-test protocol (tag ARNRUN03): this version "
        "cannot resume it; finish it with the arenite that wrote it, or run it again",
        what));
  }
  if (bytes.size() < sizeof kTag || std::memcmp(bytes.data(), kTag, sizeof kTag) != 0) {
    throw InputError(
        fmt::format("{} is not a lab-test controller state of this version (tag ARNRUN04 missing; "
                    "a checkpoint of an older arenite cannot be resumed by this one)",
                    what));
  }
  io::ArchiveReader r(bytes.data() + sizeof kTag, bytes.size() - sizeof kTag, what);
  RunState s;
  visit(r, s);
  if (!r.done())
    throw InputError(fmt::format("{} has {} unexpected trailing bytes", what,
                                 bytes.size() - sizeof kTag - r.offset()));
  if (s.checkpoint_interval_steps == 0)
    throw InputError(fmt::format("{} is inconsistent: checkpoint interval 0", what));
  return s;
}

}  // namespace arenite::lab_tests
