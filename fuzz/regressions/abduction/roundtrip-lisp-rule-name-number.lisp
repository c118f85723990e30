(B (name r) (=> (^ (||||||||||||||||p x) (q x)) (”’e  äx)))
(B (name 3) (=> (p x y) (t x)))
