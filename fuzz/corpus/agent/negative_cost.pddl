(define (domain d)
  (:predicates (p ?x))
  (:action a :parameters (?x) :precondition (p ?x) :effect (and (p ?x) (increase (total-cost) -3))))
