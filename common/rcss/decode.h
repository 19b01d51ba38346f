// Internal to mimic_rcss: helpers that turn the nodes of a SexpDocument into typed values and
// record the first failure as a Rejection. Not part of the public API.
#pragma once

#include <string_view>

#include "common/rcss/errors.h"
#include "common/rcss/numbers.h"
#include "common/rcss/sexp.h"

namespace mimic::rcss::internal {

// Reads the children of one list, left to right.
class Args {
 public:
  Args(const SexpDocument& doc, uint32_t list)
      : doc_(&doc),
        cur_(list + 1),
        left_(doc[list].arity),
        close_(doc[list].offset + doc[list].length - 1) {}

  bool empty() const { return left_ == 0; }
  uint32_t remaining() const { return left_; }
  uint32_t index() const { return cur_; }
  const Node& peek() const { return (*doc_)[cur_]; }
  // REQUIRES !empty().
  const Node& Next() {
    const Node& n = (*doc_)[cur_];
    cur_ = n.next;
    --left_;
    return n;
  }
  // Where a missing argument would have been: the list's ')'.
  uint32_t close_position() const { return close_; }
  // Byte position of the next argument, or of ')' when there is none.
  uint32_t position() const { return empty() ? close_ : peek().offset; }

 private:
  const SexpDocument* doc_;
  uint32_t cur_;
  uint32_t left_;
  uint32_t close_;
};

class Decoder {
 public:
  Decoder(const SexpDocument& doc, Rejection* rejection, ErrorReply default_reply)
      : doc_(doc), rejection_(rejection), default_reply_(default_reply) {}

  const SexpDocument& doc() const { return doc_; }
  std::string_view Text(const Node& n) const { return doc_.Text(n); }
  bool Is(const Node& n, std::string_view s) const { return doc_.Is(n, s); }
  Args ArgsOf(const Node& list) const { return Args(doc_, IndexOf(list)); }
  uint32_t IndexOf(const Node& n) const { return static_cast<uint32_t>(&n - &doc_[0]); }

  bool Fail(uint32_t position, const char* reason) {
    return Fail(default_reply_, position, reason);
  }
  bool Fail(ErrorReply reply, uint32_t position, const char* reason) {
    rejection_->reply = reply;
    rejection_->position = position;
    rejection_->reason = reason;
    return false;
  }
  void set_default_reply(ErrorReply r) { default_reply_ = r; }
  ErrorReply default_reply() const { return default_reply_; }

  // Typed reads of the next argument; on failure they record why and return false.
  bool Real(Args& a, double* out) {
    if (a.empty()) return Fail(a.position(), "missing number");
    const Node& n = a.Next();
    if (!n.is_number()) return Fail(n.offset, "expected a number");
    if (!ParseRealToken(Text(n), out)) {
      return Fail(n.offset,
                  n.kind == NodeKind::kInteger ? "integer out of range" : "number out of range");
    }
    return true;
  }
  bool Int(Args& a, int* out) {
    if (a.empty()) return Fail(a.position(), "missing integer");
    const Node& n = a.Next();
    if (n.kind != NodeKind::kInteger) return Fail(n.offset, "expected an integer");
    int32_t v = 0;
    if (!ParseIntToken(Text(n), &v)) return Fail(n.offset, "integer out of range");
    *out = v;
    return true;
  }
  bool Symbol(Args& a, std::string_view* out) {
    if (a.empty()) return Fail(a.position(), "missing word");
    const Node& n = a.Next();
    if (n.kind != NodeKind::kSymbol) return Fail(n.offset, "expected a word");
    *out = Text(n);
    return true;
  }
  // The next argument must be the symbol `word`.
  bool Expect(Args& a, std::string_view word) {
    if (a.empty()) return Fail(a.position(), "missing keyword");
    const Node& n = a.Next();
    if (!Is(n, word)) return Fail(n.offset, "unexpected word");
    return true;
  }
  // The next argument must be a list; `inner` reads its children.
  bool List(Args& a, Args* inner) {
    if (a.empty()) return Fail(a.position(), "missing list");
    const Node& n = a.Next();
    if (!n.is_list()) return Fail(n.offset, "expected a list");
    *inner = ArgsOf(n);
    return true;
  }
  // A list (name ...) whose first child is the symbol `name`; `inner` is left after the name.
  bool Item(Args& a, std::string_view name, Args* inner) {
    if (!List(a, inner)) return false;
    if (inner->empty() || !Is(inner->peek(), name))
      return Fail(inner->position(), "unexpected item");
    inner->Next();
    return true;
  }
  bool End(const Args& a) {
    if (!a.empty()) return Fail(a.position(), "too many arguments");
    return true;
  }

 private:
  const SexpDocument& doc_;
  Rejection* rejection_;
  ErrorReply default_reply_;
};

// Converts a tokenizer failure into the rejection fields.
inline bool FailSexp(SexpError e, const SexpDocument& doc, Rejection* r) {
  r->reply = ErrorReply::kIllegalCommandForm;
  r->position = doc.error_position();
  r->reason = Describe(e);
  return false;
}

}  // namespace mimic::rcss::internal
