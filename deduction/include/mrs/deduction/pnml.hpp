#pragma once

#include <string>

#include "mrs/core/diagnostics.hpp"
#include "mrs/core/result.hpp"
#include "mrs/deduction/pt_net.hpp"

namespace mrs::deduction {

/// Reads a place/transition net from PNML (ISO/IEC 15909-2), tolerant of the dialects found in
/// the wild: with or without the PNML namespace, `ptnet` or `pnmlcoremodel` types, nodes on nested
/// pages or directly under `<net>`, reference places and transitions, whitespace around numbers,
/// PIPE's `<value>Default,N</value>`. `<toolspecific>` elements are kept verbatim.
///
/// Constructs that change the semantics of a P/T net (inhibitor, read and reset arcs, in any of
/// their spellings; high-level net types) are errors, never read as normal arcs. Every problem
/// is reported, as `file:line:column: message`.
[[nodiscard]] core::Result<PtNet, core::Diagnostics> read_pnml_file(const std::string& path);
[[nodiscard]] core::Result<PtNet, core::Diagnostics> read_pnml(const std::string& text,
                                                               const std::string& file_name);

/// Writes strict standard PNML (2009 grammar, ptnet type, one page), with every kept
/// `<toolspecific>` element back in place.
[[nodiscard]] std::string write_pnml(const PtNet& net);

}  // namespace mrs::deduction
