(define (domain d)
  (:requirements :fluents)
  (:predicates (p ?x)))
