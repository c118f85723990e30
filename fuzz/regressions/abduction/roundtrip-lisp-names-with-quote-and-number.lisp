(O (name it's) (^ (p$q A :3) (3 B) (a'b C)))
