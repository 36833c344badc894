#include "mrs/deduction/pnml.hpp"

#include <tinyxml2.h>

#include <charconv>
#include <fstream>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace mrs::deduction {
namespace {

using tinyxml2::XMLElement;

constexpr const char* kNamespace = "http://www.pnml.org/version-2009/grammar/pnml";
constexpr const char* kPtNetType = "http://www.pnml.org/version-2009/grammar/ptnet";

std::string_view local_name(const XMLElement* e) {
  std::string_view n = e->Name();
  const auto colon = n.find(':');
  return colon == std::string_view::npos ? n : n.substr(colon + 1);
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

const XMLElement* child(const XMLElement* e, std::string_view name) {
  for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    if (local_name(c) == name) return c;
  }
  return nullptr;
}

class Reader {
 public:
  Reader(const std::string& text, std::string file) : file_(std::move(file)) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines_.push_back(line);
  }

  void error(const XMLElement* at, const std::string& message) {
    int line = at ? at->GetLineNum() : 0;
    int column = 0;
    if (at && line > 0 && static_cast<std::size_t>(line) <= lines_.size()) {
      const auto pos =
          lines_[static_cast<std::size_t>(line - 1)].find(std::string("<") + at->Name());
      if (pos != std::string::npos) column = static_cast<int>(pos) + 1;
    }
    diags_.add(file_, line, column, message);
  }

  // The text of a label: <text>..</text>, or PIPE's <value>..</value>.
  std::optional<std::string> label_text(const XMLElement* label) {
    if (!label) return std::nullopt;
    if (const auto* t = child(label, "text"))
      return std::string(trim(t->GetText() ? t->GetText() : ""));
    if (const auto* v = child(label, "value")) {
      return std::string(trim(v->GetText() ? v->GetText() : ""));
    }
    return std::nullopt;
  }

  // A non-negative count from a marking or inscription label; `fallback` when there is none.
  std::uint32_t count(const XMLElement* label, std::uint32_t fallback, const char* what,
                      const std::string& owner) {
    auto text = label_text(label);
    if (!text) return fallback;
    std::string_view v = *text;
    // PIPE writes "<token class>,<count>"; several classes would make this a coloured net.
    if (const auto comma = v.find(','); comma != std::string_view::npos) {
      if (v.find(',', comma + 1) != std::string_view::npos) {
        error(label, std::string(what) + " of " + owner + " has several token classes ('" + *text +
                         "'); MRS reads place/transition nets only");
        return fallback;
      }
      v = trim(v.substr(comma + 1));
    }
    if (v.empty()) return fallback;
    std::uint32_t n = 0;
    const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), n);
    if (ec != std::errc() || ptr != v.data() + v.size()) {
      error(label,
            std::string(what) + " of " + owner + " is not a non-negative integer: '" + *text + "'");
      return fallback;
    }
    return n;
  }

  std::vector<ToolSpecific> tool_specific(const XMLElement* e) {
    std::vector<ToolSpecific> out;
    for (auto* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
      if (local_name(c) != "toolspecific") continue;
      tinyxml2::XMLPrinter printer(nullptr, true);
      c->Accept(&printer);
      out.push_back({c->Attribute("tool") ? c->Attribute("tool") : "",
                     c->Attribute("version") ? c->Attribute("version") : "", printer.CStr()});
    }
    return out;
  }

  bool claim_id(const XMLElement* e, const std::string& id) {
    if (id.empty()) {
      error(e, std::string("<") + e->Name() + "> has no id");
      return false;
    }
    if (!ids_.emplace(id, e->GetLineNum()).second) {
      error(e, "duplicate id '" + id + "' (first at line " + std::to_string(ids_[id]) + ")");
      return false;
    }
    return true;
  }

  // Places, transitions, references and arcs on this page and the pages inside it.
  void collect(const XMLElement* container) {
    for (auto* e = container->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const auto name = local_name(e);
      const std::string id = e->Attribute("id") ? e->Attribute("id") : "";
      if (name == "page") {
        collect(e);
      } else if (name == "place") {
        if (!claim_id(e, id)) continue;
        const auto p = net_.add_place(
            id, count(child(e, "initialMarking"), 0, "initial marking", "place " + id),
            label_text(child(e, "name")).value_or(""));
        net_.places[p].tool_specific = tool_specific(e);
      } else if (name == "transition") {
        if (!claim_id(e, id)) continue;
        const auto t = net_.add_transition(id, label_text(child(e, "name")).value_or(""));
        net_.transitions[t].tool_specific = tool_specific(e);
      } else if (name == "referencePlace" || name == "referenceTransition") {
        if (!claim_id(e, id)) continue;
        refs_[id] = {e->Attribute("ref") ? e->Attribute("ref") : "", e};
      } else if (name == "arc") {
        arcs_.push_back(e);
      } else if (name == "inhibitor" || name == "reset" || name == "read") {
        error(e, "<" + std::string(name) +
                     "> arcs are not supported: MRS reads place/transition "
                     "nets only");
      }
      // Anything else (name, graphics, toolspecific, finalmarkings, token classes) does not
      // change the net's behaviour; names and tool data are read above where they belong.
    }
  }

  // Follows reference nodes to the node they stand for.
  std::string resolve(std::string id, const XMLElement* arc) {
    for (int hops = 0; hops < 64; ++hops) {
      auto it = refs_.find(id);
      if (it == refs_.end()) return id;
      id = it->second.first;
    }
    error(arc, "reference nodes form a cycle at '" + id + "'");
    return {};
  }

  void connect_arcs() {
    // Nodes by id: looking each arc's ends up in the lists was quadratic (NeoElection-PT-3,
    // 5840 arcs among 1988 nodes, spent a fifth of `mrs nets check --deadlock` on it).
    std::unordered_map<std::string, std::uint32_t> place_of, transition_of;
    for (std::uint32_t i = 0; i < net_.places.size(); ++i) place_of.emplace(net_.places[i].id, i);
    for (std::uint32_t i = 0; i < net_.transitions.size(); ++i) {
      transition_of.emplace(net_.transitions[i].id, i);
    }
    const auto lookup = [](const auto& index,
                           const std::string& id) -> std::optional<std::uint32_t> {
      const auto it = index.find(id);
      if (it == index.end()) return std::nullopt;
      return it->second;
    };
    for (const auto* a : arcs_) {
      const std::string id = a->Attribute("id") ? a->Attribute("id") : "";
      const std::string what = "arc " + (id.empty() ? std::string("(no id)") : id);
      const char* type = a->Attribute("type");
      std::string kind = type ? type : "normal";
      if (const auto* at = child(a, "arctype")) kind = label_text(at).value_or(kind);
      if (kind != "normal") {
        error(a, what + " is an arc of type '" + kind +
                     "': MRS reads place/transition nets "
                     "only and will not read it as a normal arc");
        continue;
      }
      const std::string src = resolve(a->Attribute("source") ? a->Attribute("source") : "", a);
      const std::string dst = resolve(a->Attribute("target") ? a->Attribute("target") : "", a);
      const auto weight = count(child(a, "inscription"), 1, "inscription", what);
      if (weight == 0) {
        error(a, what + " has weight 0");
        continue;
      }
      const auto sp = lookup(place_of, src);
      const auto st = lookup(transition_of, src);
      const auto dp = lookup(place_of, dst);
      const auto dt = lookup(transition_of, dst);
      if (sp && dt) {
        net_.add_input(*dt, *sp, weight);
      } else if (st && dp) {
        net_.add_output(*st, *dp, weight);
      } else if (!sp && !st) {
        error(a, what + ": unknown source '" + src + "'");
      } else if (!dp && !dt) {
        error(a, what + ": unknown target '" + dst + "'");
      } else {
        error(a, what + " must join a place and a transition ('" + src + "' -> '" + dst + "')");
      }
    }
  }

  core::Result<PtNet, core::Diagnostics> read(const std::string& text) {
    tinyxml2::XMLDocument doc;
    if (doc.Parse(text.data(), text.size()) != tinyxml2::XML_SUCCESS) {
      diags_.add(file_, doc.ErrorLineNum(), 0,
                 std::string("not well-formed XML: ") + doc.ErrorName() +
                     (doc.ErrorStr() ? std::string(" (") + doc.ErrorStr() + ")" : ""));
      return core::Failure{std::move(diags_)};
    }
    const XMLElement* root = doc.RootElement();
    if (!root || local_name(root) != "pnml") {
      error(root, "not a PNML file: the root element is not <pnml>");
      return core::Failure{std::move(diags_)};
    }
    const XMLElement* net = child(root, "net");
    if (!net) {
      error(root, "no <net> in this PNML file");
      return core::Failure{std::move(diags_)};
    }
    if (const char* type = net->Attribute("type")) {
      const std::string_view t = type;
      const bool pt = t.ends_with("/ptnet") || t.ends_with("/pnmlcoremodel") ||
                      t.ends_with("/inhibitorptnet") || t == "P/T net" || t == "ptnet";
      if (!pt) {
        error(net, "net type '" + std::string(t) +
                       "' is not a place/transition net; MRS reads P/T nets only");
      }
    }
    net_.id = net->Attribute("id") ? net->Attribute("id") : "";
    net_.name = label_text(child(net, "name")).value_or("");
    net_.tool_specific = tool_specific(net);
    collect(net);
    connect_arcs();
    if (!diags_.empty()) return core::Failure{std::move(diags_)};
    return std::move(net_);
  }

 private:
  std::string file_;
  std::vector<std::string> lines_;
  core::Diagnostics diags_;
  PtNet net_;
  std::unordered_map<std::string, int> ids_;
  std::unordered_map<std::string, std::pair<std::string, const XMLElement*>> refs_;
  std::vector<const XMLElement*> arcs_;
};

void add_text_label(tinyxml2::XMLDocument& doc, XMLElement* parent, const char* label,
                    const std::string& text) {
  auto* l = doc.NewElement(label);
  auto* t = doc.NewElement("text");
  t->SetText(text.c_str());
  l->InsertEndChild(t);
  parent->InsertEndChild(l);
}

void add_tool_specific(tinyxml2::XMLDocument& doc, XMLElement* parent,
                       const std::vector<ToolSpecific>& items) {
  for (const auto& ts : items) {
    tinyxml2::XMLDocument frag;
    if (frag.Parse(ts.xml.c_str()) != tinyxml2::XML_SUCCESS || !frag.RootElement()) continue;
    parent->InsertEndChild(frag.RootElement()->DeepClone(&doc));
  }
}

}  // namespace

core::Result<PtNet, core::Diagnostics> read_pnml(const std::string& text,
                                                 const std::string& file_name) {
  Reader reader(text, file_name);
  return reader.read(text);
}

core::Result<PtNet, core::Diagnostics> read_pnml_file(const std::string& path) {
  auto text = core::read_text_file(path);
  if (!text) return core::Failure{std::move(text).error()};
  return read_pnml(*text, path);
}

std::string write_pnml(const PtNet& net) {
  tinyxml2::XMLDocument doc;
  doc.InsertEndChild(doc.NewDeclaration());
  auto* root = doc.NewElement("pnml");
  root->SetAttribute("xmlns", kNamespace);
  doc.InsertEndChild(root);
  auto* n = doc.NewElement("net");
  n->SetAttribute("id", net.id.empty() ? "net" : net.id.c_str());
  n->SetAttribute("type", kPtNetType);
  root->InsertEndChild(n);
  if (!net.name.empty()) add_text_label(doc, n, "name", net.name);
  add_tool_specific(doc, n, net.tool_specific);
  auto* page = doc.NewElement("page");
  page->SetAttribute("id", "page");
  n->InsertEndChild(page);
  for (const auto& p : net.places) {
    auto* e = doc.NewElement("place");
    e->SetAttribute("id", p.id.c_str());
    if (!p.name.empty()) add_text_label(doc, e, "name", p.name);
    if (p.initial > 0) add_text_label(doc, e, "initialMarking", std::to_string(p.initial));
    add_tool_specific(doc, e, p.tool_specific);
    page->InsertEndChild(e);
  }
  for (const auto& t : net.transitions) {
    auto* e = doc.NewElement("transition");
    e->SetAttribute("id", t.id.c_str());
    if (!t.name.empty()) add_text_label(doc, e, "name", t.name);
    add_tool_specific(doc, e, t.tool_specific);
    page->InsertEndChild(e);
  }
  int arc = 0;
  const auto add_arc = [&](const std::string& src, const std::string& dst, std::uint32_t w) {
    auto* e = doc.NewElement("arc");
    e->SetAttribute("id", ("a" + std::to_string(++arc)).c_str());
    e->SetAttribute("source", src.c_str());
    e->SetAttribute("target", dst.c_str());
    if (w != 1) add_text_label(doc, e, "inscription", std::to_string(w));
    page->InsertEndChild(e);
  };
  for (const auto& t : net.transitions) {
    for (const auto& a : t.pre) add_arc(net.places[a.place].id, t.id, a.weight);
    for (const auto& a : t.post) add_arc(t.id, net.places[a.place].id, a.weight);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace mrs::deduction
