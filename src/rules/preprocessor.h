// Preprocess: the part of the C preprocessor that Soufflé programs use
// (Soufflé runs every program through one), applied to the lexer's tokens.
//
// Contract, for the kPreprocessor tokens (lines starting with '#'):
//  - `#include "file"` (or <file>) becomes `.include "file"`: the file is
//    read as .include reads it (relative to the including file). Unlike
//    cpp, macros do not cross it: the included file is preprocessed on its
//    own, so it neither sees the includer's macros nor gives the includer
//    its own.
//  - `#define NAME tokens...` (object-like) replaces every later identifier
//    NAME with those tokens (expanded again, a macro never inside itself),
//    each located where NAME stood; `#undef NAME` ends it. Comments in a
//    directive line are removed (// to its end, /* */ as a space).
//    Expansion stops at 256 nested macros or 1,000,000 tokens (an error).
//  - `#ifdef NAME`, `#ifndef NAME`, `#if 0`, `#if 1`, `#else`, `#endif`
//    keep or drop the tokens between them (nested).
//  - Line markers (`# 12 "file"`), `#pragma` and an empty `#` are dropped.
//  - Anything else (`#if` with an expression, `#elif`, function-like
//    macros, `#error`) becomes a kError token at the directive that names
//    it, as does an #else or #endif without #if and an #if left open.
// Other tokens pass through unchanged; the result ends with the kEnd token.
#pragma once

#include <vector>

#include "rules/lexer.h"

namespace semloc::rules {

std::vector<Token> Preprocess(std::vector<Token> tokens);

}  // namespace semloc::rules
