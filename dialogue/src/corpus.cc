// SPDX-License-Identifier: MIT
// Generated tutor corpus: templates × vocabulary × paraphrases with gold forms and intentions.
#include "curio/dialogue/corpus.h"

#include <fmt/format.h>

#include <cctype>
#include <functional>

#include "curio/core/rng.h"

namespace curio::dialogue {
namespace {

using Cs = std::vector<Constraint>;

const std::vector<std::string> kColours{"red",  "green", "blue",  "yellow", "orange", "white",
                                        "black", "brown", "pink", "purple", "grey"};
const std::vector<std::string> kShapes{"compact", "elongated", "round", "flat"};
const std::vector<std::string> kTypes{
    "milk box", "banana", "corn flakes", "pepsi can", "coke can", "tea box", "ice tea bottle",
    "coffee box", "mug", "bottle", "cup", "box", "can", "apple", "ball", "book", "sponge", "jar",
    "toy car", "cereal box", "juice box", "teddy bear"};
const std::vector<std::string> kNewTypes{"stapler", "kettle", "teapot", "flower pot", "torch",
                                         "glue stick", "whisk", "ladle", "pine cone", "candle"};
const std::vector<std::string> kNewColours{"mauve", "teal", "beige", "magenta", "cyan",
                                           "olive", "turquoise", "crimson", "lilac", "ochre"};

std::string Art(const std::string& w) {
  const char c = w.empty() ? 'x' : w[0];
  return (c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u') ? "an " + w : "a " + w;
}

std::string SetName(ConceptSet s) { return std::string(ConceptSetName(s)); }

std::string Cons(const Cs& cs) {
  std::string s;
  for (const auto& c : cs) s += (s.empty() ? "" : ",") + SetName(c.set) + "=" + c.value;
  return s;
}
std::string Ref(Deixis d, const Cs& cs) {
  std::string s(DeixisName(d));
  if (!cs.empty()) s += "[" + Cons(cs) + "]";
  return s;
}

struct Gen {
  Rng& rng;
  template <typename T>
  const T& Pick(const std::vector<T>& v) {
    return v[static_cast<std::size_t>(rng.UniformInt(v.size()))];
  }
  ConceptSet AdjSet() { return rng.Bernoulli(0.7) ? ConceptSet::kColour : ConceptSet::kShape; }
  std::string AdjValue(ConceptSet s) { return s == ConceptSet::kColour ? Pick(kColours) : Pick(kShapes); }
};

PendingQuestion Pending(QuestionKind k, ConceptSet f, std::string h, ReferringExpression about,
                        std::string id) {
  PendingQuestion q;
  q.kind = k;
  q.feature = f;
  q.hypothesis = std::move(h);
  q.about = std::move(about);
  q.about_id = std::move(id);
  return q;
}

const ReferringExpression kThisRef{Deixis::kThis, {}, "this"};

// Surface variation: case of the first letter, final punctuation.
std::string Surface(std::string text, bool question, Rng& rng) {
  if (rng.Bernoulli(0.8)) text[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(text[0])));
  const double u = rng.Uniform();
  if (question) {
    text += u < 0.85 ? "?" : "";
  } else {
    text += u < 0.75 ? "." : u < 0.9 ? "!" : "";
  }
  return text;
}

using Template = std::function<CorpusItem(Gen&)>;

std::vector<std::pair<std::string, Template>> Templates() {
  std::vector<std::pair<std::string, Template>> t;
  // tellThis(v): colour / shape / type of the attended object.
  t.emplace_back("tell_value", [](Gen& g) {
    CorpusItem it;
    const int kind = static_cast<int>(g.rng.UniformInt(3));
    const ConceptSet set = kind == 0 ? ConceptSet::kColour : kind == 1 ? ConceptSet::kShape : ConceptSet::kType;
    const std::string v = set == ConceptSet::kColour ? g.Pick(kColours)
                          : set == ConceptSet::kShape ? g.Pick(kShapes) : g.Pick(kTypes);
    const std::string w = set == ConceptSet::kType ? Art(v) : v;
    const std::vector<std::string> forms =
        set == ConceptSet::kType
            ? std::vector<std::string>{"this is " + w, "this object is " + w, "this one is " + w,
                                       "this thing is " + w}
            : std::vector<std::string>{"this is " + Art(v + " object"), "this is " + v,
                                       "this object is " + v, "this one is " + v,
                                       "the " + SetName(set) + " of this object is " + v,
                                       "this is " + v + " in " + SetName(set)};
    it.utterance = g.Pick(forms);
    it.gold_form = "decl:ascribe(this; " + SetName(set) + "=" + v + ")";
    it.gold = {IntentionKind::kTeach, set, "", {{set, v}}, true, Deixis::kThis, {}, "", {}};
    return it;
  });
  // Two properties at once.
  t.emplace_back("tell_two", [](Gen& g) {
    CorpusItem it;
    const std::string c = g.Pick(kColours);
    if (g.rng.Bernoulli(0.5)) {
      const std::string s = g.Pick(kShapes);
      it.utterance = "this is " + Art(c + " " + s + " object");
      it.gold.asserted = {{ConceptSet::kColour, c}, {ConceptSet::kShape, s}};
    } else {
      const std::string ty = g.Pick(kTypes);
      it.utterance = "this is " + Art(c + " " + ty);
      it.gold.asserted = {{ConceptSet::kColour, c}, {ConceptSet::kType, ty}};
    }
    it.gold_form = "decl:ascribe(this; " + Cons(it.gold.asserted) + ")";
    it.gold.kind = IntentionKind::kTeach;
    it.gold.feature = ConceptSet::kColour;
    it.gold.asserted_polarity = true;
    it.gold.deixis = Deixis::kThis;
    return it;
  });
  // "The red object is a coke can." / "The coke can is red."
  t.emplace_back("tell_definite", [](Gen& g) {
    CorpusItem it;
    const std::string c = g.Pick(kColours);
    const std::string ty = g.Pick(kTypes);
    it.gold.kind = IntentionKind::kTeach;
    it.gold.asserted_polarity = true;
    it.gold.deixis = Deixis::kDefinite;
    if (g.rng.Bernoulli(0.5)) {
      it.utterance = "the " + c + " object is " + Art(ty);
      it.gold.feature = ConceptSet::kType;
      it.gold.asserted = {{ConceptSet::kType, ty}};
      it.gold.about = {{ConceptSet::kColour, c}};
    } else {
      it.utterance = g.rng.Bernoulli(0.5) ? "the " + ty + " is " + c : "the " + ty + " is " + c + " in colour";
      it.gold.feature = ConceptSet::kColour;
      it.gold.asserted = {{ConceptSet::kColour, c}};
      it.gold.about = {{ConceptSet::kType, ty}};
    }
    it.gold_form = "decl:ascribe(" + Ref(Deixis::kDefinite, it.gold.about) + "; " +
                   Cons(it.gold.asserted) + ")";
    return it;
  });
  // Negative teaching.
  t.emplace_back("tell_negative", [](Gen& g) {
    CorpusItem it;
    const ConceptSet set = g.AdjSet();
    const std::string v = g.AdjValue(set);
    it.utterance = g.Pick(std::vector<std::string>{"this is not " + v, "this object is not " + v,
                                                   "this one is not " + v});
    it.gold_form = "decl:ascribe(this; not " + SetName(set) + "=" + v + ")";
    it.gold = {IntentionKind::kTeach, set, "", {{set, v}}, false, Deixis::kThis, {}, "", {}};
    return it;
  });
  // askValue(c, v): "What shape is the yellow object?"
  t.emplace_back("ask_value", [](Gen& g) {
    CorpusItem it;
    const ConceptSet asked = g.rng.Bernoulli(0.5) ? ConceptSet::kColour : ConceptSet::kShape;
    Cs about;
    std::string np;
    if (asked == ConceptSet::kShape && g.rng.Bernoulli(0.5)) {
      const std::string c = g.Pick(kColours);
      about = {{ConceptSet::kColour, c}};
      np = "the " + c + (g.rng.Bernoulli(0.8) ? " object" : " one");
    } else {
      const std::string ty = g.Pick(kTypes);
      about = {{ConceptSet::kType, ty}};
      np = "the " + ty;
    }
    const std::string a = SetName(asked);
    it.utterance = g.Pick(std::vector<std::string>{
        "what " + a + " is " + np, "what is the " + a + " of " + np, "which " + a + " is " + np,
        "do you know the " + a + " of " + np, "do you know what " + a + " " + np + " is"});
    const bool know = it.utterance.rfind("do you know", 0) == 0;
    it.gold_form = std::string("int:wh(") + (know ? "know " : "") + a + "; " +
                   Ref(Deixis::kDefinite, about) + ")";
    it.gold = {IntentionKind::kAskOpen, asked, "", {}, std::nullopt, Deixis::kDefinite, about, "", {}};
    return it;
  });
  // "What is the green object?" / "What is this?"
  t.emplace_back("ask_type", [](Gen& g) {
    CorpusItem it;
    if (g.rng.Bernoulli(0.5)) {
      const ConceptSet set = g.AdjSet();
      const std::string v = g.AdjValue(set);
      it.utterance = g.Pick(std::vector<std::string>{"what is the " + v + " object",
                                                     "what kind of object is the " + v + " object",
                                                     "what type of object is the " + v + " one"});
      it.gold = {IntentionKind::kAskOpen, ConceptSet::kType, "", {}, std::nullopt,
                 Deixis::kDefinite, {{set, v}}, "", {}};
    } else {
      const bool that = g.rng.Bernoulli(0.3);
      it.utterance = that ? "what is that" : g.Pick(std::vector<std::string>{"what is this", "what is this object", "what is this thing"});
      it.gold = {IntentionKind::kAskOpen, ConceptSet::kType, "", {}, std::nullopt,
                 that ? Deixis::kThat : Deixis::kThis, {}, "", {}};
    }
    it.gold_form = "int:wh(type; " + Ref(it.gold.deixis, it.gold.about) + ")";
    return it;
  });
  // "Do you know what this is?"
  t.emplace_back("ask_know", [](Gen& g) {
    CorpusItem it;
    it.utterance = g.Pick(std::vector<std::string>{"do you know what this is",
                                                   "do you know what this object is",
                                                   "do you know what this one is"});
    it.gold_form = "int:wh(know any; this)";
    it.gold = {IntentionKind::kAskOpen, std::nullopt, "", {}, std::nullopt, Deixis::kThis, {}, "", {}};
    return it;
  });
  // Polar questions.
  t.emplace_back("ask_polar", [](Gen& g) {
    CorpusItem it;
    const int form = static_cast<int>(g.rng.UniformInt(4));
    std::string np;
    Deixis d = Deixis::kDefinite;
    Cs about;
    ConceptSet set = ConceptSet::kColour;
    std::string v;
    if (form == 0) {  // Is the coke can blue?
      const std::string ty = g.Pick(kTypes);
      about = {{ConceptSet::kType, ty}};
      set = g.AdjSet();
      v = g.AdjValue(set);
      it.utterance = g.rng.Bernoulli(0.8) ? "is the " + ty + " " + v
                                          : "is the " + SetName(set) + " of the " + ty + " " + v;
    } else if (form == 1) {  // Is this red?
      d = g.rng.Bernoulli(0.7) ? Deixis::kThis : Deixis::kThat;
      set = g.AdjSet();
      v = g.AdjValue(set);
      it.utterance = std::string("is ") + (d == Deixis::kThis ? g.Pick(std::vector<std::string>{"this", "this object", "this one"}) : "that one") + " " + v;
    } else if (form == 2) {  // Is this a mug?
      d = Deixis::kThis;
      set = ConceptSet::kType;
      v = g.Pick(kTypes);
      it.utterance = "is this " + Art(v);
    } else {  // Is the red object elongated?
      const std::string c = g.Pick(kColours);
      about = {{ConceptSet::kColour, c}};
      set = g.rng.Bernoulli(0.5) ? ConceptSet::kShape : ConceptSet::kType;
      v = set == ConceptSet::kShape ? g.Pick(kShapes) : g.Pick(kTypes);
      it.utterance = "is the " + c + " object " + (set == ConceptSet::kType ? Art(v) : v);
    }
    it.gold_form = "int:polar(" + Ref(d, about) + "; " + SetName(set) + "=" + v + ")";
    it.gold = {IntentionKind::kAskPolar, set, v, {}, std::nullopt, d, about, "", {}};
    return it;
  });
  // answerPolar after the robot's polar question or reference check.
  t.emplace_back("answer_polar", [](Gen& g) {
    CorpusItem it;
    const bool yes = g.rng.Bernoulli(0.5);
    if (g.rng.Bernoulli(0.75)) {
      const ConceptSet set = g.rng.Bernoulli(0.2) ? ConceptSet::kType : g.AdjSet();
      const std::string h = set == ConceptSet::kType ? g.Pick(kTypes) : g.AdjValue(set);
      it.pending = Pending(QuestionKind::kPolar, set, h, kThisRef, "o1");
      it.gold = {IntentionKind::kAnswerPolar, set, h, {}, yes, Deixis::kThis, {}, "", QuestionKind::kPolar};
    } else {
      const std::string ty = g.Pick(kTypes);
      ReferringExpression about{Deixis::kDefinite, {{ConceptSet::kType, ty}}, "the " + ty};
      it.pending = Pending(QuestionKind::kIfValue, ConceptSet::kType, ty, about, "o2");
      it.gold = {IntentionKind::kAnswerPolar, ConceptSet::kType, ty, {}, yes, Deixis::kDefinite,
                 {{ConceptSet::kType, ty}}, "", QuestionKind::kIfValue};
    }
    it.previous = it.pending->about;
    const std::vector<std::string> y{"yes", "yeah", "yep", "yes, it is", "yes it is", "yes, this is"};
    const std::vector<std::string> n{"no", "nope", "no, it is not", "no it isn't", "no, this is not"};
    it.utterance = g.Pick(yes ? y : n);
    const bool ellipsis = it.utterance.find(" is") != std::string::npos;
    const bool this_ = it.utterance.find("this") != std::string::npos;
    it.gold_form = std::string("decl:polarity(") + (yes ? "yes" : "no") +
                   (ellipsis ? (this_ ? "; this" : "; it") : "") +
                   (ellipsis && !yes ? "; not" : "") + ")";
    return it;
  });
  // answerOpen(v) after "What colour is this object?"
  t.emplace_back("answer_open", [](Gen& g) {
    CorpusItem it;
    const int k = static_cast<int>(g.rng.UniformInt(3));
    const ConceptSet set = k == 0 ? ConceptSet::kColour : k == 1 ? ConceptSet::kShape : ConceptSet::kType;
    it.pending = Pending(QuestionKind::kOpen, set, "", kThisRef, "o1");
    it.previous = kThisRef;
    const std::string v = set == ConceptSet::kType ? g.Pick(kTypes) : g.AdjValue(set);
    const std::string w = set == ConceptSet::kType ? Art(v) : v;
    const std::string subj = g.Pick(std::vector<std::string>{"it", "this", "it's", "this one"});
    it.utterance = subj == "it's" ? "it's " + w : subj + " is " + w;
    const std::string d = (subj == "this" || subj == "this one") ? "this" : "it";
    it.gold_form = "decl:ascribe(" + d + "; " + SetName(set) + "=" + v + ")";
    it.gold = {IntentionKind::kAnswerOpen, set, "", {{set, v}}, true, Deixis::kThis, {}, "", QuestionKind::kOpen};
    return it;
  });
  // Correction: "No. This is yellow." after "Is this red?"
  t.emplace_back("correct", [](Gen& g) {
    CorpusItem it;
    const ConceptSet set = g.rng.Bernoulli(0.25) ? ConceptSet::kType : g.AdjSet();
    const auto& pool = set == ConceptSet::kType ? kTypes : set == ConceptSet::kColour ? kColours : kShapes;
    const std::string h = g.Pick(pool);
    std::string v = g.Pick(pool);
    while (v == h) v = g.Pick(pool);
    it.pending = Pending(QuestionKind::kPolar, set, h, kThisRef, "o1");
    it.previous = kThisRef;
    const std::string w = set == ConceptSet::kType ? Art(v) : v;
    const int form = static_cast<int>(g.rng.UniformInt(4));
    const std::string body = (form == 1 ? "it is " : "this is ") + w;
    it.utterance = form == 0 ? "no. " + body : form == 1 ? "no, " + body : form == 2 ? "no " + body : body;
    const std::string d = form == 1 ? "it" : "this";
    it.gold_form = std::string(form == 3 ? "" : "decl:polarity(no) ; ") + "decl:ascribe(" + d +
                   "; " + SetName(set) + "=" + v + ")";
    it.gold = {IntentionKind::kCorrect, set, h, {{set, v}}, false, Deixis::kThis, {}, "", QuestionKind::kPolar};
    return it;
  });
  // Answers that carry more than the question asked for ("Yes, it is red." to "Is this red?";
  // "It is a yellow elongated object." to "What colour is this object?").
  t.emplace_back("answer_extra", [](Gen& g) {
    CorpusItem it;
    it.previous = kThisRef;
    const std::string c = g.Pick(kColours);
    if (g.rng.Bernoulli(0.5)) {
      it.pending = Pending(QuestionKind::kPolar, ConceptSet::kColour, c, kThisRef, "o1");
      it.utterance = g.rng.Bernoulli(0.5) ? "yes, it is " + c : "yes. this is " + Art(c + " object");
      const bool it_ = it.utterance.find(", it") != std::string::npos;
      it.gold_form = std::string("decl:polarity(yes) ; decl:ascribe(") + (it_ ? "it" : "this") +
                     "; colour=" + c + ")";
      it.gold = {IntentionKind::kAnswerPolar, ConceptSet::kColour, c, {{ConceptSet::kColour, c}},
                 true, Deixis::kThis, {}, "", QuestionKind::kPolar};
    } else {
      const std::string s = g.Pick(kShapes);
      it.pending = Pending(QuestionKind::kOpen, ConceptSet::kColour, "", kThisRef, "o1");
      it.utterance = g.rng.Bernoulli(0.5) ? "it is " + Art(c + " " + s + " object")
                                          : "it's " + Art(c + " " + s + " one");
      it.gold_form = "decl:ascribe(it; colour=" + c + ",shape=" + s + ")";
      it.gold = {IntentionKind::kAnswerOpen, ConceptSet::kColour, "",
                 {{ConceptSet::kColour, c}, {ConceptSet::kShape, s}}, true, Deixis::kThis, {}, "",
                 QuestionKind::kOpen};
    }
    return it;
  });
  // "That's a mug." / "What colour is that one?"
  t.emplace_back("that_one", [](Gen& g) {
    CorpusItem it;
    if (g.rng.Bernoulli(0.5)) {
      const std::string ty = g.Pick(kTypes);
      it.utterance = g.rng.Bernoulli(0.5) ? "that's " + Art(ty) : "that one is " + Art(ty);
      it.gold_form = "decl:ascribe(that; type=" + ty + ")";
      it.gold = {IntentionKind::kTeach, ConceptSet::kType, "", {{ConceptSet::kType, ty}}, true,
                 Deixis::kThat, {}, "", {}};
    } else {
      const ConceptSet set = g.rng.Bernoulli(0.5) ? ConceptSet::kColour : ConceptSet::kShape;
      it.utterance = "what " + SetName(set) + " is that one";
      it.gold_form = "int:wh(" + SetName(set) + "; that)";
      it.gold = {IntentionKind::kAskOpen, set, "", {}, std::nullopt, Deixis::kThat, {}, "", {}};
    }
    return it;
  });
  // Requests.
  t.emplace_back("request", [](Gen& g) {
    CorpusItem it;
    const int form = static_cast<int>(g.rng.UniformInt(5));
    const std::string c = g.Pick(kColours);
    const std::string ty = g.Pick(kTypes);
    const std::string please = g.rng.Bernoulli(0.3) ? "please " : "";
    it.gold.kind = IntentionKind::kRequest;
    if (form == 0) {
      it.utterance = please + "show me something " + c;
      it.gold.action = "show";
      it.gold.deixis = Deixis::kIndefinite;
      it.gold.about = {{ConceptSet::kColour, c}};
    } else if (form == 1) {
      it.utterance = please + "show me " + Art(ty);
      it.gold.action = "show";
      it.gold.deixis = Deixis::kIndefinite;
      it.gold.about = {{ConceptSet::kType, ty}};
    } else if (form == 2) {
      it.utterance = g.Pick(std::vector<std::string>{"point at the ", "could you point to the ", "can you point at the "}) + c + " object";
      it.gold.action = "point";
      it.gold.deixis = Deixis::kDefinite;
      it.gold.about = {{ConceptSet::kColour, c}};
    } else if (form == 3) {
      it.utterance = please + "look at the " + ty;
      it.gold.action = "look";
      it.gold.deixis = Deixis::kDefinite;
      it.gold.about = {{ConceptSet::kType, ty}};
    } else {
      it.utterance = please + "look around";
      it.gold.action = "look around";
    }
    if (!it.gold.about.empty()) it.gold.feature = it.gold.about[0].set;
    it.gold_form = "imp:request(" + it.gold.action +
                   (it.gold.deixis == Deixis::kNone ? "" : "; " + Ref(it.gold.deixis, it.gold.about)) + ")";
    return it;
  });
  // Open vocabulary: a new object type or colour.
  t.emplace_back("new_word", [](Gen& g) {
    CorpusItem it;
    const int form = static_cast<int>(g.rng.UniformInt(3));
    if (form == 0) {
      const std::string ty = g.Pick(kNewTypes);
      it.utterance = "this is " + Art(ty);
      it.gold_form = "decl:ascribe(this; type=" + ty + ") new{type=" + ty + "}";
      it.gold = {IntentionKind::kTeach, ConceptSet::kType, "", {{ConceptSet::kType, ty}}, true, Deixis::kThis, {}, "", {}};
    } else if (form == 1) {
      const std::string c = g.Pick(kNewColours);
      it.utterance = "this is " + Art(c + " object");
      it.gold_form = "decl:ascribe(this; open=" + c + ") new{open=" + c + "}";
      it.gold = {IntentionKind::kTeach, ConceptSet::kColour, "", {{ConceptSet::kColour, c}}, true, Deixis::kThis, {}, "", {}};
    } else {
      const std::string c = g.Pick(kNewColours);
      const ConceptSet set = g.rng.Bernoulli(0.5) ? ConceptSet::kColour : ConceptSet::kShape;
      it.pending = Pending(QuestionKind::kOpen, set, "", kThisRef, "o1");
      it.previous = kThisRef;
      it.utterance = "it is " + c;
      it.gold_form = "decl:ascribe(it; open=" + c + ") new{open=" + c + "}";
      it.gold = {IntentionKind::kAnswerOpen, set, "", {{set, c}}, true, Deixis::kThis, {}, "", QuestionKind::kOpen};
    }
    return it;
  });
  // Anaphora to the previous referent.
  t.emplace_back("anaphora", [](Gen& g) {
    CorpusItem it;
    const std::string ty = g.Pick(kTypes);
    it.previous = ReferringExpression{Deixis::kDefinite, {{ConceptSet::kType, ty}}, "the " + ty};
    const Cs about{{ConceptSet::kType, ty}};
    const int form = static_cast<int>(g.rng.UniformInt(3));
    const ConceptSet set = g.AdjSet();
    const std::string v = g.AdjValue(set);
    if (form == 0) {
      it.utterance = g.rng.Bernoulli(0.5) ? "what " + SetName(set) + " is it" : "what " + SetName(set) + " it is";
      it.gold_form = "int:wh(" + SetName(set) + "; it)";
      it.gold = {IntentionKind::kAskOpen, set, "", {}, std::nullopt, Deixis::kDefinite, about, "", {}};
    } else if (form == 1) {
      it.utterance = "is it " + v;
      it.gold_form = "int:polar(it; " + SetName(set) + "=" + v + ")";
      it.gold = {IntentionKind::kAskPolar, set, v, {}, std::nullopt, Deixis::kDefinite, about, "", {}};
    } else {
      it.utterance = g.rng.Bernoulli(0.5) ? "it is " + v : "its " + SetName(set) + " is " + v;
      it.gold_form = "decl:ascribe(it; " + SetName(set) + "=" + v + ")";
      it.gold = {IntentionKind::kTeach, set, "", {{set, v}}, true, Deixis::kDefinite, about, "", {}};
    }
    return it;
  });
  // Two sentences about one referent: "The blue object is a bottle. It is elongated."
  t.emplace_back("two_sentences", [](Gen& g) {
    CorpusItem it;
    const std::string c = g.Pick(kColours);
    const std::string ty = g.Pick(kTypes);
    const std::string s = g.Pick(kShapes);
    it.utterance = "the " + c + " object is " + Art(ty) + ". it is " + s;
    it.gold_form = "decl:ascribe(definite[colour=" + c + "]; type=" + ty +
                   ") ; decl:ascribe(it; shape=" + s + ")";
    it.gold = {IntentionKind::kTeach, ConceptSet::kType, "", {{ConceptSet::kType, ty}, {ConceptSet::kShape, s}},
               true, Deixis::kDefinite, {{ConceptSet::kColour, c}}, "", {}};
    return it;
  });
  return t;
}

bool IsQuestion(const CorpusItem& it) {
  return it.gold_form.rfind("int:", 0) == 0;
}

}  // namespace

Status CorpusOptions::Validate() const {
  if (size < 1) return InvalidArgument(fmt::format("CorpusOptions::size = {}; must be >= 1", size));
  return Status::Ok();
}

Result<std::vector<CorpusItem>> GenerateCorpus(const CorpusOptions& options) {
  CURIO_RETURN_IF_ERROR(options.Validate());
  Rng rng(options.seed);
  Gen g{rng};
  const auto templates = Templates();
  std::vector<CorpusItem> out;
  out.reserve(static_cast<std::size_t>(options.size));
  for (int i = 0; i < options.size; ++i) {
    const auto& [name, make] = templates[static_cast<std::size_t>(rng.UniformInt(templates.size()))];
    CorpusItem it = make(g);
    it.template_name = name;
    it.utterance = Surface(it.utterance, IsQuestion(it), rng);
    out.push_back(std::move(it));
  }
  return out;
}

void PrepareState(const CorpusItem& item, DialogueState& state) {
  state.ClearPendingQuestion();
  if (item.previous) state.SetPreviousReferent(*item.previous, item.pending ? item.pending->about_id : "");
  if (item.pending) state.SetPendingQuestion(*item.pending);
}

std::string CompareIntention(const Intention& in, const GoldIntention& g) {
  std::string d;
  auto add = [&](const std::string& field, const std::string& got, const std::string& want) {
    if (got != want) d += fmt::format("{}{}: got \"{}\", want \"{}\"", d.empty() ? "" : "; ", field, got, want);
  };
  auto opt_set = [](const std::optional<ConceptSet>& s) { return s ? SetName(*s) : std::string("-"); };
  auto opt_bool = [](const std::optional<bool>& b) { return b ? std::string(*b ? "true" : "false") : std::string("-"); };
  add("kind", std::string(IntentionKindName(in.kind)), std::string(IntentionKindName(g.kind)));
  add("feature", opt_set(in.feature), opt_set(g.feature));
  add("hypothesis", in.hypothesis, g.hypothesis);
  add("asserted", Cons(in.asserted), Cons(g.asserted));
  add("asserted_polarity", opt_bool(in.asserted_polarity), opt_bool(g.asserted_polarity));
  add("about", Ref(in.about.deixis, in.about.constraints), Ref(g.deixis, g.about));
  add("action", in.action, g.action);
  add("answers", in.answers ? std::string(QuestionKindName(in.answers->kind)) : "-",
      g.answers ? std::string(QuestionKindName(*g.answers)) : "-");
  return d;
}

}  // namespace curio::dialogue
