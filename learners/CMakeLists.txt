# learners
