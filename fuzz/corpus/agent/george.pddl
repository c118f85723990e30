; SPDX-License-Identifier: MIT
; George's planning domain for curio (PDDL subset, see docs/agent.md "Planning domain").
; Re-expressed from the action set and costs of the original George domain
; (george.domain.year4.mapl, CogX; costs in SYSTEM.md "Known parameters"). Numeric thresholds are
; compiled away by the problem generator (agent/src/george.cc): it asserts the boolean facts
; polar-allowed, autonomous-ok, describable, certain-value, believed-value and unknown-value
; from the recognition posteriors, as George's MAPL preprocessing did (paper §2.8).
;
; Executor mapping (Table 3): analyse-proto-object -> attend; ask-open -> askThisOpen;
; ask-polar -> askThisPolar; learn-* -> update; unlearn -> unlearn; point-to-object -> point;
; verify-reference-by-describing -> askIfValue; verify-reference-after-pointing -> askIfPoint;
; answer-* -> answerValue; look-around -> lookAround; ask-for-object -> askForObject.
(define (domain george)
  (:requirements :strips :typing :action-costs :negative-preconditions :equality)
  (:types thing concept value question view - object)
  (:predicates
    ; perception
    (proto-object ?o - thing)            ; a stable SOI was seen
    (analysed ?o - thing)                ; attended: a visual object exists
    (in-focus ?o - thing)                ; "this object" is unambiguous for the tutor
    ; recognition (compiled from posteriors)
    (polar-allowed ?o - thing ?c - concept ?v - value)
    (autonomous-ok ?o - thing ?c - concept ?v - value)
    (describable ?o - thing ?c - concept ?v - value) ; believed (>= 0.4), common ground, unique
    (certain-value ?o - thing ?c - concept ?v - value)
    (believed-value ?o - thing ?c - concept ?v - value)
    (unknown-value ?o - thing ?c - concept)
    ; learning
    (label-known ?o - thing ?c - concept)     ; the tutor gave (or will give) the value
    (learned ?o - thing ?c - concept)
    (rejected ?o - thing ?c - concept ?v - value) ; the tutor said "no" to v
    (unlearned ?o - thing ?c - concept ?v - value)
    ; reference
    (candidate ?q - question ?o - thing)
    (sole-candidate ?q - question ?o - thing)
    (asked-concept ?q - question ?c - concept)
    (resolved ?q - question ?o - thing)
    (answered ?q - question)
    (pointed-at ?o - thing)
    (arm-resting)
    ; exploration and introspection
    (unviewed ?w - view)
    (scene-explored)
    (model-weak ?c - concept ?v - value)
    (sample-requested ?c - concept))
  (:functions (learn-cost ?c - concept) - number (total-cost) - number)

  (:action analyse-proto-object :parameters (?o - thing)
    :precondition (proto-object ?o)
    :effect (and (analysed ?o) (increase (total-cost) 1)))

  ; --- situated learning (Table 5: tutor-driven, autonomous, tutor-assisted) ---
  (:action ask-open :parameters (?o - thing ?c - concept)
    :precondition (and (analysed ?o) (in-focus ?o))
    :effect (and (label-known ?o ?c) (increase (total-cost) 2)))
  (:action ask-polar :parameters (?o - thing ?c - concept ?v - value)
    :precondition (and (analysed ?o) (in-focus ?o) (polar-allowed ?o ?c ?v))
    :effect (and (label-known ?o ?c) (increase (total-cost) 1)))
  (:action learn-from-label :parameters (?o - thing ?c - concept)
    :precondition (and (analysed ?o) (label-known ?o ?c))
    :effect (and (learned ?o ?c) (increase (total-cost) (learn-cost ?c))))
  (:action learn-autonomously :parameters (?o - thing ?c - concept ?v - value)
    :precondition (and (analysed ?o) (autonomous-ok ?o ?c ?v))
    :effect (and (learned ?o ?c) (increase (total-cost) (learn-cost ?c))))
  (:action unlearn :parameters (?o - thing ?c - concept ?v - value)
    :precondition (rejected ?o ?c ?v)
    :effect (and (unlearned ?o ?c ?v) (increase (total-cost) (learn-cost ?c))))

  ; --- reference: describe verbally (1) if a unique believed common-ground property exists,
  ;     otherwise point (2) and verify (2), then retract the arm (2) ---
  (:action accept-sole-candidate :parameters (?q - question ?o - thing)
    :precondition (sole-candidate ?q ?o)
    :effect (and (resolved ?q ?o)))
  (:action verify-reference-by-describing :parameters (?q - question ?o - thing ?c - concept ?v - value)
    :precondition (and (candidate ?q ?o) (describable ?o ?c ?v) (not (asked-concept ?q ?c)))
    :effect (and (resolved ?q ?o) (increase (total-cost) 1)))
  (:action point-to-object :parameters (?o - thing)
    :precondition (and (arm-resting) (analysed ?o))
    :effect (and (pointed-at ?o) (not (arm-resting)) (in-focus ?o) (increase (total-cost) 2)))
  (:action verify-reference-after-pointing :parameters (?q - question ?o - thing)
    :precondition (and (candidate ?q ?o) (pointed-at ?o))
    :effect (and (resolved ?q ?o) (increase (total-cost) 2)))
  (:action retract-arm :parameters (?o - thing)
    :precondition (pointed-at ?o)
    :effect (and (arm-resting) (not (pointed-at ?o)) (increase (total-cost) 2)))

  ; --- answers with certainty levels (SYSTEM.md: "It is" / "I think" / "I don't know") ---
  (:action answer-certain :parameters (?q - question ?o - thing ?c - concept ?v - value)
    :precondition (and (resolved ?q ?o) (asked-concept ?q ?c) (certain-value ?o ?c ?v))
    :effect (and (answered ?q) (increase (total-cost) 1)))
  (:action answer-belief :parameters (?q - question ?o - thing ?c - concept ?v - value)
    :precondition (and (resolved ?q ?o) (asked-concept ?q ?c) (believed-value ?o ?c ?v))
    :effect (and (answered ?q) (increase (total-cost) 1)))
  (:action answer-dont-know :parameters (?q - question ?o - thing ?c - concept)
    :precondition (and (resolved ?q ?o) (asked-concept ?q ?c) (unknown-value ?o ?c))
    :effect (and (answered ?q) (increase (total-cost) 1)))

  ; --- exploring the scene and non-situated tutor-assisted learning (curio's costs) ---
  (:action look-around :parameters (?w - view)
    :precondition (and (unviewed ?w) (arm-resting))
    :effect (and (scene-explored) (not (unviewed ?w)) (increase (total-cost) 1)))
  (:action ask-for-object :parameters (?c - concept ?v - value)
    :precondition (and (model-weak ?c ?v) (arm-resting))
    :effect (and (sample-requested ?c) (increase (total-cost) 2))))
