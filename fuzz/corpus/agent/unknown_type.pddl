(define (domain d)
  (:predicates (p ?x))
  (:action a :parameters (?x - thing) :effect (p ?x)))
