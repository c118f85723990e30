(define (problem d))
