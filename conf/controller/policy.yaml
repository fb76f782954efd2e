# The learnt policy of `checkpoint=` (gcpo evaluate): it has no parameters of its own.
name: policy
