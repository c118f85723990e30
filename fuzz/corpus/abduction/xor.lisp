(B (name n) (xor (p x) (q x)))
