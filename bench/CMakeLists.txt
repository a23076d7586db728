# benchmarks are added with their issues
