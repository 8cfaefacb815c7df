// FrameSession: frame-scoped incremental evaluation for the localizer and
// the plausibility filter (DESIGN.md "Frame-scoped evaluation").
//
// Usage:
//   FrameSession session(program, db, {"det"});   // relations frames fill
//   ... load static facts into db ...
//   session.Materialize();                       // once: the static fixpoint
//   for each frame:
//     session.BeginFrame();
//     session.Insert("det", tuple); ...          // the frame's facts
//     session.Evaluate();                        // derive their consequences
//     ... read relations (rows >= session.static_size(r) are this frame's) ...
//     session.EndFrame();                        // drop facts and consequences
//
// Contract:
//  - After Evaluate() every relation holds exactly what a from-scratch
//    evaluation of the program on static facts + frame facts would give
//    (as a set; row order may differ).
//  - A relation is *volatile* if it is a frame relation or depends on one.
//    Volatile strata that only depend positively on volatile relations are
//    evaluated incrementally: semi-naive with the frame's rows as the first
//    delta, so the work per frame follows the frame's consequences, not the
//    size of the static database (lookups into static relations go through
//    the indexes the rules need; Materialize() freezes the relations frames
//    never change into read-only indexes, Engine::FreezeStatic). Strata
//    that negate or aggregate a volatile relation, or read such a stratum,
//    are recomputed in full for the frame (their static content is saved by
//    Materialize() and restored by EndFrame(); keep such relations small or
//    empty in the static state).
//  - EndFrame() restores every relation to its static content: volatile
//    relations are truncated to their pre-frame sizes
//    (kb::Relation::Truncate, cost proportional to the rows removed).
//  - Limits (EngineOptions) apply per frame and throw Error(kLimit); the
//    session stays usable: EndFrame() still restores the static state.
//  - A frame relation must not be derived by a recomputed stratum (checked
//    in the constructor, Error(kInput)). Not thread-safe.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "kb/database.h"
#include "rules/analysis.h"
#include "rules/engine.h"
#include "rules/functors.h"

namespace semloc::rules {

class FrameSession {
 public:
  FrameSession(const AnalyzedProgram& program, kb::Database& db,
               const std::vector<std::string>& frame_relations, EngineOptions options = {},
               const FunctorRegistry* functors = nullptr);

  void Materialize();

  void BeginFrame();
  // Inserts a frame fact into a frame relation; true if it was new.
  bool Insert(const std::string& relation, std::span<const kb::Word> tuple);
  void Evaluate();
  void EndFrame();

  bool in_frame() const { return in_frame_; }
  kb::Relation& relation(const std::string& name);
  // Rows the relation had before the frame (its static size).
  size_t static_size(const std::string& name) const;
  Engine& engine() { return engine_; }
  // True if the stratum holding `relation` is recomputed per frame.
  bool IsRecomputed(const std::string& relation) const;
  bool IsVolatile(const std::string& relation) const;

 private:
  enum class Mode { kStatic, kIncremental, kRecompute };
  int Id(const std::string& name) const;

  const AnalyzedProgram& program_;
  Engine engine_;
  std::vector<bool> frame_relation_;
  std::vector<bool> volatile_;
  std::vector<Mode> stratum_mode_;
  std::vector<size_t> static_sizes_;
  std::vector<std::vector<kb::Word>> saved_;  // static rows of recomputed relations
  std::vector<size_t> zeros_;                 // base of recomputed strata
  bool materialized_ = false;
  bool in_frame_ = false;
};

}  // namespace semloc::rules
