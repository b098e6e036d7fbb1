// libFuzzer target: the raw-file readers (GSI, CSV, LandXML, JobXML, ANTEX) and the project written from what
// they accept. Any input must end in a refusal (InputError: exit 2) or setups that write and read
// back as a project; an InternalError, any other exception, a crash or a sanitizer report is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "leverarm/core/error.hpp"
#include "leverarm/io/antex.hpp"
#include "leverarm/io/import_raw.hpp"
#include "leverarm/io/read_project.hpp"
#include "leverarm/io/write_project.hpp"

extern "C" int LLVMFuzzerTestOneInput(std::uint8_t const* data, std::size_t size) {
  std::string const text(reinterpret_cast<char const*>(data), size);
  try {
    (void)leverarm::io::antex_pco_neu_m(text, "fuzz.atx", "LVA_GEODETIC1 NONE", "G01");
  } catch (leverarm::InternalError const&) {
    throw;
  } catch (leverarm::Error const&) {
  }
  leverarm::io::RawImport imported;
  try {
    // The text picks the reader, so that one corpus drives all four.
    if (leverarm::io::looks_like_xml(text)) {
      imported = size % 2 == 0 ? leverarm::io::import_landxml(text, "fuzz.xml")
                               : leverarm::io::import_jobxml(text, "fuzz.jxl");
    } else {
      imported = !text.empty() && text[0] == '*' ? leverarm::io::import_gsi(text, "fuzz.gsi", "S1")
                 : size % 2 == 0                 ? leverarm::io::import_gsi(text, "fuzz.gsi", "S1")
                                                 : leverarm::io::import_csv(text, "fuzz.csv", "S1");
    }
  } catch (leverarm::InternalError const&) {
    throw;
  } catch (leverarm::Error const&) {
    return 0;  // refused with a message: exit 2
  }
  leverarm::Survey base;
  base.markers.push_back({"M1", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), {}});
  try {
    leverarm::Survey const merged = leverarm::io::merge_into(base, imported.setups);
    std::string const written =
        leverarm::io::write_project(merged, leverarm::AngleUnit::gon, leverarm::io::NumberStyle::rounded);
    (void)leverarm::io::parse_project(written, "fuzz-written.yaml");
  } catch (leverarm::InternalError const&) {
    throw;
  } catch (leverarm::InputError const&) {
    // A name GSI allows but a project refuses (e.g. a station named like a marker) is exit 2.
  }
  return 0;
}
