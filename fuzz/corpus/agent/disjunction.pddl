(define (domain d)
  (:predicates (p ?x))
  (:action a :parameters (?x) :precondition (or (p ?x) (p ?x)) :effect (p ?x)))
