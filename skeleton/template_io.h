// Body template files "hullcap-template/1" (docs/formats.md, "Template"): one JSON file holding the
// skeleton of the scan pose, the segmented surface points, an optional mesh and the provenance.
#pragma once

#include "skeleton/body_template.h"

#include <string>

namespace hullcap {

// Writes the template atomically. Positions are stored to 1e-5 m, normals to 1e-4. Throws InputError
// when the template fails Check() or the file cannot be written.
void SaveTemplate(const BodyTemplate& body, const std::string& path);
std::string TemplateToJson(const BodyTemplate& body);

// Reads and validates a template file: the skeleton as KinematicModel::Build checks it, the surface
// and mesh as BodyTemplate::Check does. Throws InputError naming the file and the field.
BodyTemplate LoadTemplate(const std::string& path);
BodyTemplate ParseTemplate(const std::string& json_text, const std::string& source);

}  // namespace hullcap
