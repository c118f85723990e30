(B (name r) (=> (^ (p x) (q x)) (r x)))
(B (name s) (=> (p x y) (t x)))
