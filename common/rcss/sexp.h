// The s-expression layer of the rcss codec (SPEC.md section 8, "Transport"): one pass over a
// datagram that produces a flat, preorder array of nodes (lists and atoms) that point into the
// caller's text. Nothing is allocated per token, the node array is reused from call to call, and
// size, node count and nesting depth are capped, so any byte string is accepted or rejected in
// linear time and bounded memory.
//
// Lexical rules (chosen to match rcssserver 19's flex player-command lexer where it matters):
//  * Whitespace is space, \t, \n, \r, \v, \f. (The flex lexer knows only space, \t, \n; the
//    sscanf-based trainer and init parsers take any isspace(). We take the union.)
//  * A datagram is one or more top-level lists, e.g. "(dash 100)(done)". Atoms outside a list are
//    rejected. Trailing NULs and whitespace are ignored. A NUL followed by anything else is an
//    "embedded NUL" and is rejected (rcssserver would silently ignore everything after it).
//  * A quoted string is '"', any bytes except '"' and NUL, '"'. There are no escapes (rcssserver
//    has none). Parentheses inside a string are plain characters.
//  * Any other run of bytes up to whitespace, '(', ')', '"' or NUL is an atom; its bytes must be
//    printable ASCII (0x21..0x7e).
//  * Numbers follow the flex grammar: INT = [+-]?[0-9]+, REAL = [+-]?[0-9]*\.[0-9]+, with an
//    optional exponent [eE][+-]?[0-9]+ on either. So "1e5", ".5" and "+3" are numbers, while "1.",
//    "nan", "inf", "0x10" and "1.5.5" are symbols (where rcssserver's flex lexer would split
//    "1.5.5" into two reals, we keep it one atom and reject it where a number is expected).
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

namespace mimic::rcss {

enum class NodeKind : uint8_t { kList, kSymbol, kInteger, kReal, kString };

// One list or atom. Children of a list at index i are at i+1 .. next-1 (preorder).
struct Node {
  uint32_t offset = 0;  // byte offset in the text: '(' for a list, first content byte for a string
  uint32_t length = 0;  // bytes: a list includes both parentheses, a string excludes its quotes
  uint32_t next = 0;    // index one past this node's subtree (its next sibling, if any)
  uint16_t arity = 0;   // a list's number of direct children; 0 for atoms
  NodeKind kind = NodeKind::kSymbol;

  bool is_list() const { return kind == NodeKind::kList; }
  bool is_number() const { return kind == NodeKind::kInteger || kind == NodeKind::kReal; }
};

// Caps that make hostile input cheap to reject. The defaults fit every rcssserver message
// (server_param, the longest, is about 8 KB with a few hundred nodes and depth 2).
struct SexpLimits {
  uint32_t max_bytes = 65535;  // longer input is rejected before it is scanned
  uint32_t max_nodes = 16384;  // lists plus atoms
  uint32_t max_depth = 32;     // a top-level list has depth 1
};

enum class SexpError : uint8_t {
  kNone,
  kEmpty,               // no list at all (only whitespace / NULs, or nothing)
  kTooLong,             // more than max_bytes
  kTooManyNodes,        // more than max_nodes
  kTooDeep,             // nesting deeper than max_depth
  kUnbalancedOpen,      // a '(' is never closed
  kUnbalancedClose,     // a ')' without its '('
  kUnterminatedString,  // a '"' is never closed
  kEmbeddedNul,         // a NUL followed by something other than NULs / whitespace
  kInvalidByte,         // a control or non-ASCII byte outside a string
  kTopLevelAtom,        // an atom or string outside every list
  kListTooLong,         // a list with more than 65535 children
};

// "unbalanced ')'" etc.; never null.
const char* Describe(SexpError e);

// A tokenized datagram. Reuse one per connection (or per thread) so that the node array is
// allocated once. Not thread-safe; the text passed to Parse must outlive every use of the nodes.
class SexpDocument {
 public:
  SexpDocument() = default;

  // Tokenizes `text`. On failure returns the error, sets error_position() to the offending byte
  // and leaves the document empty.
  SexpError Parse(std::string_view text, const SexpLimits& limits = {});

  uint32_t error_position() const { return error_position_; }
  std::string_view text() const { return text_; }
  uint32_t size() const { return size_; }
  const Node& operator[](uint32_t i) const { return nodes_[i]; }
  uint32_t num_top_level() const { return num_top_level_; }

  // The bytes of a node: an atom's text, a string's content (no quotes), a list with its parens.
  std::string_view Text(const Node& n) const { return text_.substr(n.offset, n.length); }
  // Text(n) == s, for atoms.
  bool Is(const Node& n, std::string_view s) const {
    return n.kind == NodeKind::kSymbol && Text(n) == s;
  }

 private:
  std::string_view text_;
  std::vector<Node> nodes_;  // only grows; the first size_ are this parse's
  uint32_t size_ = 0;
  uint32_t num_top_level_ = 0;
  uint32_t error_position_ = 0;
};

}  // namespace mimic::rcss
