// Single-pass s-expression tokenizer over a string_view; see sexp.h for the lexical rules.
#include "common/rcss/sexp.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace mimic::rcss {
namespace {

enum CharClass : uint8_t { kAtomChar, kSpace, kOpen, kClose, kQuote, kNul, kBad };

constexpr std::array<uint8_t, 256> MakeClassTable() {
  std::array<uint8_t, 256> t{};
  for (int c = 0; c < 256; ++c) {
    if (c >= 0x21 && c <= 0x7e) {
      t[c] = kAtomChar;
    } else {
      t[c] = kBad;
    }
  }
  for (char c : {' ', '\t', '\n', '\r', '\v', '\f'}) t[static_cast<uint8_t>(c)] = kSpace;
  t['('] = kOpen;
  t[')'] = kClose;
  t['"'] = kQuote;
  t[0] = kNul;
  return t;
}
constexpr std::array<uint8_t, 256> kClass = MakeClassTable();

// Hard cap on nesting, whatever SexpLimits says; sizes the parent stack.
constexpr uint32_t kDepthHardCap = 256;

bool IsDigit(char c) {
  return c >= '0' && c <= '9';
}

// INT = [+-]?[0-9]+, REAL = [+-]?[0-9]*\.[0-9]+, either with [eE][+-]?[0-9]+; else a symbol.
NodeKind ClassifyAtom(const char* p, size_t n) {
  size_t i = 0;
  if (p[0] == '+' || p[0] == '-') i = 1;
  const size_t int_begin = i;
  while (i < n && IsDigit(p[i])) ++i;
  const size_t int_digits = i - int_begin;
  bool real = false;
  if (i < n && p[i] == '.') {
    ++i;
    const size_t frac_begin = i;
    while (i < n && IsDigit(p[i])) ++i;
    if (i == frac_begin) return NodeKind::kSymbol;
    real = true;
  } else if (int_digits == 0) {
    return NodeKind::kSymbol;
  }
  if (i < n && (p[i] == 'e' || p[i] == 'E')) {
    ++i;
    if (i < n && (p[i] == '+' || p[i] == '-')) ++i;
    const size_t exp_begin = i;
    while (i < n && IsDigit(p[i])) ++i;
    if (i == exp_begin) return NodeKind::kSymbol;
    real = true;
  }
  if (i != n) return NodeKind::kSymbol;
  return real ? NodeKind::kReal : NodeKind::kInteger;
}

}  // namespace

const char* Describe(SexpError e) {
  switch (e) {
    case SexpError::kNone:
      return "no error";
    case SexpError::kEmpty:
      return "empty message";
    case SexpError::kTooLong:
      return "message too long";
    case SexpError::kTooManyNodes:
      return "too many tokens";
    case SexpError::kTooDeep:
      return "nesting too deep";
    case SexpError::kUnbalancedOpen:
      return "unbalanced '('";
    case SexpError::kUnbalancedClose:
      return "unbalanced ')'";
    case SexpError::kUnterminatedString:
      return "unterminated string";
    case SexpError::kEmbeddedNul:
      return "embedded NUL";
    case SexpError::kInvalidByte:
      return "invalid byte";
    case SexpError::kTopLevelAtom:
      return "token outside a list";
    case SexpError::kListTooLong:
      return "list too long";
  }
  return "unknown error";
}

SexpError SexpDocument::Parse(std::string_view text, const SexpLimits& limits) {
  text_ = text;
  size_ = 0;
  num_top_level_ = 0;
  error_position_ = 0;
  auto fail = [this](SexpError e, size_t pos) {
    size_ = 0;
    num_top_level_ = 0;
    error_position_ = static_cast<uint32_t>(pos);
    return e;
  };
  if (text.size() > limits.max_bytes) return fail(SexpError::kTooLong, limits.max_bytes);
  const uint32_t max_depth = std::min(limits.max_depth, kDepthHardCap);
  // The densest input, "(a(a(a...", has two nodes per three bytes; so `bound` nodes always fit.
  // The array only ever grows, so a reused document allocates (and clears) nothing.
  const size_t bound = text.size() / 3 * 2 + 2;
  const size_t max_nodes = std::min<size_t>(limits.max_nodes, bound);
  if (nodes_.size() < max_nodes) nodes_.resize(max_nodes);
  Node* const nodes = nodes_.data();
  uint32_t count = 0;

  std::array<uint32_t, kDepthHardCap> open;   // indices of the open lists
  std::array<uint32_t, kDepthHardCap> arity;  // their children so far
  uint32_t depth = 0;
  const char* const p = text.data();
  const size_t n = text.size();
  size_t i = 0;

  while (i < n) {
    const uint8_t cls = kClass[static_cast<uint8_t>(p[i])];
    if (cls == kSpace) {
      ++i;
      continue;
    }
    if (cls == kAtomChar || cls == kQuote) {
      if (depth == 0) return fail(SexpError::kTopLevelAtom, i);
      if (count >= max_nodes) return fail(SexpError::kTooManyNodes, i);
      if (arity[depth - 1] == UINT16_MAX) return fail(SexpError::kListTooLong, i);
      ++arity[depth - 1];
      Node& node = nodes[count];
      if (cls == kAtomChar) {
        size_t j = i + 1;
        while (j < n && kClass[static_cast<uint8_t>(p[j])] == kAtomChar) ++j;
        const char c0 = p[i];
        const bool maybe_number = IsDigit(c0) || c0 == '-' || c0 == '+' || c0 == '.';
        node.offset = static_cast<uint32_t>(i);
        node.length = static_cast<uint32_t>(j - i);
        node.kind = maybe_number ? ClassifyAtom(p + i, j - i) : NodeKind::kSymbol;
        i = j;
      } else {
        const size_t begin = i + 1;
        const void* close = std::memchr(p + begin, '"', n - begin);
        if (close == nullptr) return fail(SexpError::kUnterminatedString, i);
        const size_t end = static_cast<const char*>(close) - p;
        if (const void* nul = std::memchr(p + begin, '\0', end - begin)) {
          return fail(SexpError::kEmbeddedNul, static_cast<const char*>(nul) - p);
        }
        node.offset = static_cast<uint32_t>(begin);
        node.length = static_cast<uint32_t>(end - begin);
        node.kind = NodeKind::kString;
        i = end + 1;
      }
      node.arity = 0;
      node.next = ++count;
      continue;
    }
    switch (cls) {
      case kOpen: {
        if (depth == max_depth) return fail(SexpError::kTooDeep, i);
        if (count >= max_nodes) return fail(SexpError::kTooManyNodes, i);
        if (depth > 0) {
          if (arity[depth - 1] == UINT16_MAX) return fail(SexpError::kListTooLong, i);
          ++arity[depth - 1];
        } else {
          ++num_top_level_;
        }
        open[depth] = count;
        arity[depth] = 0;
        ++depth;
        Node& node = nodes[count++];
        node.offset = static_cast<uint32_t>(i);
        node.kind = NodeKind::kList;
        ++i;
        break;
      }
      case kClose: {
        if (depth == 0) return fail(SexpError::kUnbalancedClose, i);
        --depth;
        Node& list = nodes[open[depth]];
        list.length = static_cast<uint32_t>(i + 1 - list.offset);
        list.next = count;
        list.arity = static_cast<uint16_t>(arity[depth]);
        ++i;
        break;
      }
      case kNul: {
        for (size_t j = i; j < n; ++j) {
          const uint8_t c = kClass[static_cast<uint8_t>(p[j])];
          if (c != kNul && c != kSpace) return fail(SexpError::kEmbeddedNul, i);
        }
        i = n;
        break;
      }
      default:  // kBad
        return fail(SexpError::kInvalidByte, i);
    }
  }
  if (depth > 0) return fail(SexpError::kUnbalancedOpen, nodes[open[depth - 1]].offset);
  if (num_top_level_ == 0) return fail(SexpError::kEmpty, 0);
  size_ = count;
  return SexpError::kNone;
}

}  // namespace mimic::rcss
