#pragma once
//! The [plant] table of an experiment file and of the harness's --config: a preset (ideal:
//! PlantOptions::ideal(), realistic: PlantOptions::realistic(), else the defaults), a label,
//! then PlantOptions fields on top (seed among them), each by the one reader (reader.hpp).
//! The true robot's tables (robot: Params fields, robot_error: relative errors of them) are
//! read here too; the harness runs the nominal robot and refuses them.

#include <string>
#include <vector>

#include <toml++/toml.h>

#include <veloce/params.hpp>
#include <veloce/plant.hpp>
#include <veloce/settings/field_error.hpp>
#include <veloce/settings/reader.hpp>

namespace veloce::settings {

struct PlantTable {
  bool ideal = false;
  bool realistic = false;
  std::string label;
  PlantOptions options;     //!< the preset's, with the table's fields on top
  TypedKeys options_typed;  //!< the PlantOptions fields the table set (path, key)
  Params robot;             //!< the defaults with [plant.robot] on top
  TypedKeys robot_typed;    //!< the Params fields [plant.robot] set
  //! [plant.robot_error]: (Params flat keyword, relative error), in order.
  std::vector<std::pair<std::string, double>> robot_error;
};

//! The keys of a [plant] table besides the PlantOptions fields.
const std::vector<std::string>& plant_table_keys();

//! Reads a [plant] table; every bad key one FieldError (robot's keys as "robot.NAME").
FieldErrors read_plant_table(const toml::table& table, PlantTable& out);

}  // namespace veloce::settings
