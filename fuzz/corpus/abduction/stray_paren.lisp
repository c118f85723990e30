(O (name e) (^ (p A) (q B))) )
