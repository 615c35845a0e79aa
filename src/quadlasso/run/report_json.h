#pragma once
//! \file report_json.h
//! Reports as JSON, one definition for every caller: `quadlasso coarsen --report` and
//! `quadlasso quality --json` write these objects, and the Python module returns them as dicts.
//! The keys are documented in docs/CLI.md.

#include <nlohmann/json.hpp>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/core/quality.h"

namespace quadlasso {

//! The report of a coarsening run: counts, goal, stop reason, warnings, every pass and, for a
//! size field, every too-fine part. Callers add what only they know (`input`, `output`,
//! `size_field`, `geo`).
nlohmann::json coarsen_report_json(const CoarsenReport& report);

//! Quality statistics (`quadlasso quality --json`).
nlohmann::json quality_json(const QualitySummary& quality);

}  // namespace quadlasso
